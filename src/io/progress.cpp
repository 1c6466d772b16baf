#include "g2n/io/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace g2n::io {

ProgressBar::ProgressBar(std::string label, std::size_t total, std::FILE* out)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      tty_(::isatty(::fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
  if (const char* mode = std::getenv("G2N_PROGRESS"); mode && std::strcmp(mode, "plain") == 0) {
    tty_ = false;
  }
  draw(true);
}

ProgressBar::~ProgressBar() {
  if (!finished_) finish();
}

void ProgressBar::tick(std::size_t steps, const std::string& note) { set(done_ + steps, note); }

void ProgressBar::set(std::size_t done, const std::string& note) {
  done_ = std::min(done, total_);
  if (!note.empty()) note_ = note;
  draw(false);
}

void ProgressBar::setTotal(std::size_t total) {
  total_ = total;
  done_ = std::min(done_, total_);
}

void ProgressBar::finish(const std::string& note) {
  if (finished_) return;
  done_ = total_;
  if (!note.empty()) note_ = note;
  draw(true);
  if (tty_) std::fputc('\n', out_);
  std::fflush(out_);
  finished_ = true;
}

void ProgressBar::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ == 0 ? 1.0 : static_cast<double>(done_) / static_cast<double>(total_);
  if (tty_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(80) && done_ != total_) return;
    last_draw_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(kWidth - filled), '-');
    const double eta = frac > 0.0 ? elapsed * (1.0 - frac) / frac : 0.0;
    std::fprintf(out_, "\r\033[K%s [%s] %zu/%zu %5.1f%% %.0fs (eta %.0fs) %s", label_.c_str(),
                 bar.c_str(), done_, total_, 100.0 * frac, elapsed, eta, note_.c_str());
    std::fflush(out_);
  } else {
    // Plain lines: at most one every 10 %, plus start and end.
    const int percent = static_cast<int>(frac * 100.0);
    if (!force && percent / 10 == last_plain_percent_ / 10) return;
    last_plain_percent_ = percent;
    std::fprintf(out_, "%s: %zu/%zu (%d%%) %.1fs %s\n", label_.c_str(), done_, total_, percent,
                 elapsed, note_.c_str());
    std::fflush(out_);
  }
}

}  // namespace g2n::io
