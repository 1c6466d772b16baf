#include "g2n/planning/plan_parser.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <utility>

namespace g2n::planning {

std::string_view toString(PlanAction a) { return a == PlanAction::kNavigate ? "navigate" : "look"; }

std::string formatSayNav(const Plan& plan) {
  std::string out;
  char buf[96];
  for (const auto& s : plan.steps) {
    out += "- ";
    out += toString(s.action);
    out += "; ";
    if (s.action == PlanAction::kNavigate) {
      if (s.target) {
        std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", s.target->x(), s.target->y());
        out += buf;
      } else {
        out += s.target_name;
      }
    } else {
      out += "(";
      for (std::size_t i = 0; i < s.objects.size(); ++i) {
        if (i) out += ", ";
        out += s.objects[i];
      }
      out += ")";
    }
    if (!s.comment.empty()) out += "; " + s.comment;
    out += "\n";
  }
  return out;
}

namespace {

// Unicode look-alikes LLMs emit, mapped to ASCII so one grammar covers them.
std::string normalizeUnicode(std::string_view in) {
  static const std::pair<std::string_view, std::string_view> kMap[] = {
      {"\xE2\x88\x92", "-"},  // minus sign
      {"\xE2\x80\x93", "-"},  // en dash
      {"\xE2\x80\x94", "-"},  // em dash
      {"\xE2\x80\xA2", "-"},  // bullet
      {"\xEF\xBC\x88", "("},  // full-width (
      {"\xEF\xBC\x89", ")"},  // full-width )
      {"\xEF\xBC\x9B", ";"},  // full-width ;
      {"\xEF\xBC\x8C", ","},  // full-width ,
      {"\xEF\xBC\x9A", ":"},  // full-width :
      {"\xC2\xA0", " "},      // no-break space
      {"\xE2\x80\x9C", "\""}, {"\xE2\x80\x9D", "\""}, {"\xE2\x80\x98", "'"}, {"\xE2\x80\x99", "'"},
  };
  std::string out;
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size();) {
    bool replaced = false;
    for (const auto& [from, to] : kMap) {
      if (in.substr(i, from.size()) == from) {
        out += to;
        i += from.size();
        replaced = true;
        break;
      }
    }
    if (!replaced) out += in[i++];
  }
  return out;
}

std::string_view trim(std::string_view s) {
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool isIdentChar(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_' ||
         static_cast<unsigned char>(c) >= 0x80;
}

// Strips matching outer brackets/quotes repeatedly: "((a, b))" → "a, b".
std::string_view stripOuter(std::string_view s) {
  s = trim(s);
  while (s.size() >= 2) {
    const char a = s.front(), b = s.back();
    if ((a == '(' && b == ')') || (a == '[' && b == ']') || (a == '{' && b == '}') ||
        (a == '"' && b == '"') || (a == '\'' && b == '\'') || (a == '`' && b == '`')) {
      s = trim(s.substr(1, s.size() - 2));
    } else {
      break;
    }
  }
  return s;
}

// Numbers not glued to an identifier (so the 3 of "chair_3" is not a coordinate).
std::vector<double> extractNumbers(std::string_view s) {
  std::vector<double> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    const bool starts = std::isdigit(static_cast<unsigned char>(c)) ||
                        ((c == '-' || c == '+' || c == '.') && i + 1 < s.size() &&
                         (std::isdigit(static_cast<unsigned char>(s[i + 1])) ||
                          (s[i + 1] == '.' && i + 2 < s.size() &&
                           std::isdigit(static_cast<unsigned char>(s[i + 2])))));
    if (!starts ||
        (i > 0 && (isIdentChar(s[i - 1]) || std::isdigit(static_cast<unsigned char>(s[i - 1]))))) {
      // Skip the whole identifier so digits inside it are not read.
      if (isIdentChar(c)) {
        while (i < s.size() &&
               (isIdentChar(s[i]) || std::isdigit(static_cast<unsigned char>(s[i]))))
          ++i;
      } else {
        ++i;
      }
      continue;
    }
    const std::string tmp(s.substr(i, std::min<std::size_t>(64, s.size() - i)));
    char* end = nullptr;
    const double v = std::strtod(tmp.c_str(), &end);
    const std::size_t used = static_cast<std::size_t>(end - tmp.c_str());
    if (used == 0) {
      ++i;
      continue;
    }
    out.push_back(v);
    i += used;
  }
  return out;
}

struct ActionWord {
  std::optional<PlanAction> action;  // nullopt: known but unsupported (open, pick, …)
  std::size_t length = 0;            // characters consumed
  std::string word;
};

std::optional<ActionWord> matchAction(std::string_view s) {
  // Longest first so "look around" wins over "look".
  static const std::pair<std::string_view, std::optional<PlanAction>> kWords[] = {
      {"navigate to", PlanAction::kNavigate},
      {"navigate", PlanAction::kNavigate},
      {"go to", PlanAction::kNavigate},
      {"goto", PlanAction::kNavigate},
      {"move to", PlanAction::kNavigate},
      {"move", PlanAction::kNavigate},
      {"look around", PlanAction::kLook},
      {"look for", PlanAction::kLook},
      {"look at", PlanAction::kLook},
      {"look", PlanAction::kLook},
      {"search", PlanAction::kLook},
      {"inspect", PlanAction::kLook},
      {"open", std::nullopt},
      {"close", std::nullopt},
      {"pick", std::nullopt},
      {"pickup", std::nullopt},
      {"place", std::nullopt},
  };
  const std::string l = lower(s);
  for (const auto& [w, a] : kWords) {
    if (l.compare(0, w.size(), w) == 0 && (l.size() == w.size() || !isIdentChar(l[w.size()]))) {
      return ActionWord{a, w.size(), std::string(w)};
    }
  }
  return std::nullopt;
}

// Drops "- ", "* ", "1. ", "1) ", "Step 1:" bullets. Returns false when the line has none.
bool stripBullet(std::string_view& line) {
  line = trim(line);
  if (line.empty()) return false;
  if (line[0] == '-' || line[0] == '*' || line[0] == '+') {
    std::size_t n = 1;
    while (n < line.size() && (line[n] == '-' || line[n] == '*')) ++n;  // "--", "**"
    line = trim(line.substr(n));
    return true;
  }
  std::size_t i = 0;
  const std::string l = lower(line.substr(0, std::min<std::size_t>(line.size(), 8)));
  if (l.rfind("step", 0) == 0) i = 4;
  while (i < line.size() && line[i] == ' ') ++i;
  const std::size_t digits_start = i;
  while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i]))) ++i;
  if (i > digits_start && i < line.size() && (line[i] == '.' || line[i] == ')' || line[i] == ':')) {
    line = trim(line.substr(i + 1));
    return true;
  }
  return false;
}

// Splits "a, b and c" into names.
std::vector<std::string> splitObjects(std::string_view arg) {
  std::vector<std::string> out;
  // " and ", " or ", "/" and "|" separate like commas.
  const std::string_view in = stripOuter(arg);
  std::string s;
  s.reserve(in.size());
  for (std::size_t i = 0; i < in.size();) {
    std::size_t skip = 0;
    for (const std::string_view sep : {" and ", " or ", "/", "|"}) {
      if (i + sep.size() <= in.size() && lower(in.substr(i, sep.size())) == sep) {
        skip = sep.size();
        break;
      }
    }
    if (skip) {
      s.push_back(',');
      i += skip;
    } else {
      s.push_back(in[i++]);
    }
  }
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(',', start), s.size());
    const std::string_view part = stripOuter(std::string_view(s).substr(start, end - start));
    if (!part.empty()) out.emplace_back(part);
    start = end + 1;
  }
  return out;
}

std::string lineTag(std::size_t line_no) { return "line " + std::to_string(line_no) + ": "; }

}  // namespace

std::optional<Vec2> parsePoint(std::string_view text) {
  const std::string norm = normalizeUnicode(text);
  const auto nums = extractNumbers(norm);
  if (nums.size() != 2 || !std::isfinite(nums[0]) || !std::isfinite(nums[1])) return std::nullopt;
  return Vec2(nums[0], nums[1]);
}

PlanParseResult parseSayNavPlan(std::string_view text_in) {
  PlanParseResult r;
  const std::string text = normalizeUnicode(text_in);
  if (trim(text).empty()) {
    r.error = "empty answer";
    return r;
  }
  std::size_t line_no = 0, pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = std::min(text.find('\n', pos), text.size());
    std::string_view line = trim(std::string_view(text).substr(pos, nl - pos));
    pos = nl + 1;
    ++line_no;
    if (line.empty() || line.rfind("```", 0) == 0) continue;
    const bool bulleted = stripBullet(line);
    // Strip markdown emphasis and a tuple form "(navigate, (x, y))".
    while (!line.empty() && (line.front() == '*' || line.front() == '`' || line.front() == '(')) {
      line = trim(line.substr(1));
    }
    if (line.empty()) continue;
    const std::string l = lower(line);
    if (l.rfind("if ", 0) == 0 || l.rfind("if,", 0) == 0) continue;  // SayNav skips conditionals
    const auto word = matchAction(line);
    if (!word) {
      if (bulleted)
        r.warnings.push_back(lineTag(line_no) + "no action in \"" + std::string(line) + "\"");
      continue;
    }
    if (!word->action) {
      r.warnings.push_back(lineTag(line_no) + "unsupported action \"" + word->word + "\" skipped");
      continue;
    }
    std::string_view rest = line.substr(word->length);
    while (!rest.empty() && (rest.front() == ';' || rest.front() == ':' || rest.front() == ',' ||
                             rest.front() == ' ' || rest.front() == '*' || rest.front() == '\t')) {
      rest.remove_prefix(1);
    }
    // Drop a trailing ')' left from the tuple form.
    std::string_view arg, comment;
    if (!rest.empty() && (rest.front() == '(' || rest.front() == '[')) {
      int depth = 0;
      std::size_t close = std::string_view::npos;
      for (std::size_t i = 0; i < rest.size(); ++i) {
        if (rest[i] == '(' || rest[i] == '[') ++depth;
        if (rest[i] == ')' || rest[i] == ']') {
          if (--depth == 0) {
            close = i;
            break;
          }
        }
      }
      if (close == std::string_view::npos) {
        arg = rest;
      } else {
        arg = rest.substr(0, close + 1);
        comment = rest.substr(close + 1);
      }
    } else {
      const auto semi = rest.find(';');
      arg = rest.substr(0, semi);
      if (semi != std::string_view::npos) comment = rest.substr(semi + 1);
    }
    while (!comment.empty() &&
           (comment.front() == ';' || comment.front() == ',' || comment.front() == ')' ||
            comment.front() == ' ' || comment.front() == '-' || comment.front() == ':')) {
      comment.remove_prefix(1);
    }
    comment = trim(comment);
    while (!comment.empty() && comment.back() == ')' &&
           std::count(comment.begin(), comment.end(), '(') <
               std::count(comment.begin(), comment.end(), ')')) {
      comment.remove_suffix(1);
    }
    PlanStep step;
    step.action = *word->action;
    step.comment = std::string(trim(comment));
    if (step.action == PlanAction::kNavigate) {
      step.target = parsePoint(arg);
      if (!step.target) {
        const auto name = stripOuter(arg);
        if (name.empty() || !extractNumbers(name).empty()) {
          r.warnings.push_back(lineTag(line_no) + "navigate without a usable (x, y) or name: \"" +
                               std::string(arg) + "\"");
          continue;
        }
        step.target_name = std::string(name);
      }
    } else {
      if (word->word != "look around") step.objects = splitObjects(arg);
    }
    r.plan.steps.push_back(std::move(step));
  }
  if (r.plan.steps.empty())
    r.error = "no plan step found (expected lines like \"- navigate; (x, y); comment\")";
  return r;
}

namespace {

std::optional<Vec2> jsonPoint(const nlohmann::json& v) {
  if (v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number()) {
    const Vec2 p(v[0].get<double>(), v[1].get<double>());
    if (p.allFinite()) return p;
    return std::nullopt;
  }
  if (v.is_object() && v.contains("x") && v.contains("y") && v["x"].is_number() &&
      v["y"].is_number()) {
    return Vec2(v["x"].get<double>(), v["y"].get<double>());
  }
  if (v.is_string()) return parsePoint(v.get<std::string>());
  return std::nullopt;
}

void parseJsonSteps(const nlohmann::json& steps, PlanParseResult& r) {
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto& s = steps[i];
    const std::string tag = "step " + std::to_string(i + 1) + ": ";
    if (!s.is_object() || !s.contains("action") || !s["action"].is_string()) {
      r.warnings.push_back(tag + "not an object with a string \"action\"");
      continue;
    }
    const auto word = matchAction(s["action"].get<std::string>());
    if (!word || !word->action) {
      r.warnings.push_back(tag + "unsupported action \"" + s["action"].get<std::string>() + "\"");
      continue;
    }
    PlanStep step;
    step.action = *word->action;
    if (s.contains("comment") && s["comment"].is_string()) step.comment = s["comment"];
    if (step.action == PlanAction::kNavigate) {
      for (const char* key : {"target", "position", "coordinates", "point", "arg", "goal"}) {
        if (s.contains(key)) {
          step.target = jsonPoint(s[key]);
          if (step.target) break;
        }
      }
      if (!step.target) {
        for (const char* key : {"object", "target_name", "name", "target", "arg"}) {
          if (s.contains(key) && s[key].is_string() &&
              !stripOuter(s[key].get<std::string>()).empty()) {
            step.target_name = std::string(stripOuter(s[key].get<std::string>()));
            break;
          }
        }
      }
      if (!step.target && step.target_name.empty()) {
        r.warnings.push_back(tag + "navigate without a usable target");
        continue;
      }
    } else {
      for (const char* key : {"objects", "object", "targets", "arg"}) {
        if (!s.contains(key)) continue;
        const auto& v = s[key];
        if (v.is_array()) {
          for (const auto& o : v)
            if (o.is_string() && !o.get<std::string>().empty()) step.objects.push_back(o);
        } else if (v.is_string()) {
          step.objects = splitObjects(v.get<std::string>());
        }
        break;
      }
    }
    r.plan.steps.push_back(std::move(step));
  }
}

}  // namespace

PlanParseResult parseJsonPlan(std::string_view text_in) {
  PlanParseResult r;
  const std::string text = normalizeUnicode(text_in);
  if (trim(text).empty()) {
    r.error = "empty answer";
    return r;
  }
  // The outermost object or array, wherever it sits in the text (fences, prose around it); the
  // one that opens first wins, the other is tried when it holds no plan.
  std::vector<std::pair<std::size_t, std::pair<char, char>>> spans;
  for (const auto& [open, close] : {std::pair{'{', '}'}, std::pair{'[', ']'}}) {
    const auto b = text.find(open);
    if (b != std::string::npos) spans.push_back({b, {open, close}});
  }
  std::sort(spans.begin(), spans.end());
  bool any_json = false;
  nlohmann::json steps_doc;
  for (const auto& [b, oc] : spans) {
    const auto e = text.rfind(oc.second);
    if (e == std::string::npos || e < b) continue;
    const auto doc = nlohmann::json::parse(text.begin() + static_cast<std::ptrdiff_t>(b),
                                           text.begin() + static_cast<std::ptrdiff_t>(e + 1),
                                           nullptr, /*allow_exceptions=*/false);
    if (doc.is_discarded()) continue;
    any_json = true;
    if (doc.is_array()) {
      steps_doc = doc;
      break;
    }
    if (doc.is_object()) {
      for (const char* key : {"plan", "steps", "actions"}) {
        if (doc.contains(key) && doc[key].is_array()) {
          steps_doc = doc[key];
          break;
        }
      }
      if (steps_doc.is_array()) break;
    }
  }
  if (!any_json) {
    r.error = "no valid JSON object or array in the answer";
    return r;
  }
  if (!steps_doc.is_array()) {
    r.error = "JSON answer has no \"plan\" array";
    return r;
  }
  const nlohmann::json* steps = &steps_doc;
  parseJsonSteps(*steps, r);
  if (r.plan.steps.empty()) r.error = "JSON plan has no usable step";
  return r;
}

PlanParseResult parsePlan(std::string_view text) {
  const auto b = text.find_first_of("{[");
  // JSON when a brace/bracket opens a line (not "(x, y)" coordinates inside a SayNav line).
  bool looks_json = false;
  if (b != std::string_view::npos) {
    const auto line_start = text.rfind('\n', b);
    const auto prefix =
        trim(text.substr(line_start == std::string_view::npos ? 0 : line_start + 1,
                         b - (line_start == std::string_view::npos ? 0 : line_start + 1)));
    looks_json = prefix.empty() || prefix == "json";
  }
  if (looks_json) {
    auto r = parseJsonPlan(text);
    if (r.ok()) return r;
    auto s = parseSayNavPlan(text);
    if (s.ok()) return s;
    return r;
  }
  return parseSayNavPlan(text);
}

}  // namespace g2n::planning
