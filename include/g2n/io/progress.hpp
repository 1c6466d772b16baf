#pragma once
// Progress for long commands: a redrawn bar on a terminal, plain lines otherwise (logs, CI).

#include <chrono>
#include <cstdio>
#include <string>

namespace g2n::io {

class ProgressBar {
 public:
  // `total` steps; `label` is printed before the bar. Output goes to `out` (stderr by default).
  ProgressBar(std::string label, std::size_t total, std::FILE* out = stderr);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void tick(std::size_t steps = 1, const std::string& note = {});
  void set(std::size_t done, const std::string& note = {});
  void setTotal(std::size_t total);
  void finish(const std::string& note = {});
  bool isTerminal() const { return tty_; }
  // Force plain-line mode (tests, or G2N_PROGRESS=plain).
  void setPlain(bool plain) { tty_ = !plain && tty_; }

 private:
  void draw(bool force);

  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::string note_;
  std::FILE* out_;
  bool tty_;
  bool finished_ = false;
  int last_plain_percent_ = -1;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace g2n::io
