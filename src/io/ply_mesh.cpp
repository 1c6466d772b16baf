#include "g2n/io/ply_mesh.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "detail/text_parse.hpp"

namespace g2n::io {

namespace fs = std::filesystem;

namespace {

enum class Type { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

Type parseType(const std::string& t, const std::string& where) {
  if (t == "char" || t == "int8") return Type::kI8;
  if (t == "uchar" || t == "uint8") return Type::kU8;
  if (t == "short" || t == "int16") return Type::kI16;
  if (t == "ushort" || t == "uint16") return Type::kU16;
  if (t == "int" || t == "int32") return Type::kI32;
  if (t == "uint" || t == "uint32") return Type::kU32;
  if (t == "float" || t == "float32") return Type::kF32;
  if (t == "double" || t == "float64") return Type::kF64;
  throw std::runtime_error(where + ": unknown property type '" + t + "'");
}

std::size_t sizeOf(Type t) {
  switch (t) {
    case Type::kI8:
    case Type::kU8:
      return 1;
    case Type::kI16:
    case Type::kU16:
      return 2;
    case Type::kI32:
    case Type::kU32:
    case Type::kF32:
      return 4;
    case Type::kF64:
      return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  Type type = Type::kF32;
  bool is_list = false;
  Type count_type = Type::kU8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

// Reads one value of type `t` (binary little-endian on a little-endian host, or ascii).
class Reader {
 public:
  Reader(std::istream& in, bool binary, const fs::path& file)
      : in_(in), binary_(binary), file_(file) {}
  double read(Type t, const std::string& what) {
    if (!binary_) {
      double v = 0;
      if (!(in_ >> v))
        throw std::runtime_error(file_.string() + ": truncated or bad ascii data in " + what);
      return v;
    }
    char buf[8];
    in_.read(buf, static_cast<std::streamsize>(sizeOf(t)));
    if (!in_) throw std::runtime_error(file_.string() + ": truncated binary data in " + what);
    switch (t) {
      case Type::kI8:
        return static_cast<double>(static_cast<std::int8_t>(buf[0]));
      case Type::kU8:
        return static_cast<double>(static_cast<std::uint8_t>(buf[0]));
      case Type::kI16: {
        std::int16_t v;
        std::memcpy(&v, buf, 2);
        return v;
      }
      case Type::kU16: {
        std::uint16_t v;
        std::memcpy(&v, buf, 2);
        return v;
      }
      case Type::kI32: {
        std::int32_t v;
        std::memcpy(&v, buf, 4);
        return v;
      }
      case Type::kU32: {
        std::uint32_t v;
        std::memcpy(&v, buf, 4);
        return v;
      }
      case Type::kF32: {
        float v;
        std::memcpy(&v, buf, 4);
        return v;
      }
      case Type::kF64: {
        double v;
        std::memcpy(&v, buf, 8);
        return v;
      }
    }
    return 0;
  }

 private:
  std::istream& in_;
  bool binary_;
  const fs::path& file_;
};

}  // namespace

TriangleMesh readPlyMesh(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open PLY file");
  std::string line;
  std::size_t n = 0;
  auto where = [&] { return detail::at(file, n); };
  if (!std::getline(in, line) || detail::trim(line) != "ply") {
    throw std::runtime_error(file.string() + ": not a PLY file (first line is not 'ply')");
  }
  n = 1;
  bool binary = false;
  std::vector<Element> elements;
  bool ended = false;
  while (std::getline(in, line)) {
    ++n;
    const auto tok = detail::splitWs(line);
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "format") {
      if (tok.size() < 2) throw std::runtime_error(where() + ": bad format line");
      if (tok[1] == "binary_little_endian") {
        binary = true;
      } else if (tok[1] != "ascii") {
        throw std::runtime_error(where() + ": format '" + tok[1] +
                                 "' not supported (ascii or binary_little_endian)");
      }
    } else if (tok[0] == "element") {
      if (tok.size() != 3) throw std::runtime_error(where() + ": expected 'element NAME COUNT'");
      elements.push_back({tok[1], static_cast<std::size_t>(detail::parseInt(tok[2], where())), {}});
    } else if (tok[0] == "property") {
      if (elements.empty()) throw std::runtime_error(where() + ": property before any element");
      Property p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        p.count_type = parseType(tok[2], where());
        p.type = parseType(tok[3], where());
        p.name = tok[4];
      } else if (tok.size() == 3) {
        p.type = parseType(tok[1], where());
        p.name = tok[2];
      } else {
        throw std::runtime_error(where() + ": bad property line '" + detail::trim(line) + "'");
      }
      elements.back().props.push_back(p);
    } else if (tok[0] == "end_header") {
      ended = true;
      break;
    } else {
      throw std::runtime_error(where() + ": unexpected header line '" + detail::trim(line) + "'");
    }
  }
  if (!ended) throw std::runtime_error(file.string() + ": header has no end_header");

  TriangleMesh mesh;
  Reader r(in, binary, file);
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1;
    for (std::size_t k = 0; k < e.props.size(); ++k) {
      if (e.props[k].name == "x") ix = static_cast<int>(k);
      if (e.props[k].name == "y") iy = static_cast<int>(k);
      if (e.props[k].name == "z") iz = static_cast<int>(k);
    }
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0)) {
      throw std::runtime_error(file.string() + ": element 'vertex' lacks x, y or z");
    }
    if (is_vertex) mesh.vertices.reserve(e.count);
    for (std::size_t i = 0; i < e.count; ++i) {
      Vec3f p = Vec3f::Zero();
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& pr = e.props[k];
        if (pr.is_list) {
          const auto cnt = static_cast<std::size_t>(r.read(pr.count_type, e.name));
          std::vector<std::uint32_t> idx(cnt);
          for (auto& v : idx) {
            const double d = r.read(pr.type, e.name);
            if (d < 0)
              throw std::runtime_error(file.string() + ": face " + std::to_string(i) +
                                       " has a negative vertex index");
            v = static_cast<std::uint32_t>(d);
          }
          if (is_face && (pr.name == "vertex_indices" || pr.name == "vertex_index")) {
            for (std::size_t t = 2; t < cnt; ++t)
              mesh.triangles.push_back({idx[0], idx[t - 1], idx[t]});
          }
        } else {
          const double v = r.read(pr.type, e.name);
          if (is_vertex) {
            if (static_cast<int>(k) == ix) p.x() = static_cast<float>(v);
            if (static_cast<int>(k) == iy) p.y() = static_cast<float>(v);
            if (static_cast<int>(k) == iz) p.z() = static_cast<float>(v);
          }
        }
      }
      if (is_vertex) mesh.vertices.push_back(p);
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (auto v : mesh.triangles[t]) {
      if (v >= mesh.vertices.size()) {
        throw std::runtime_error(file.string() + ": face " + std::to_string(t) +
                                 " indexes vertex " + std::to_string(v) + " of " +
                                 std::to_string(mesh.vertices.size()));
      }
    }
  }
  return mesh;
}

}  // namespace g2n::io
