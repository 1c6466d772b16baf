#pragma once
// Outputs are written to a temporary file beside the target and renamed over it, so a killed run
// never leaves a half-written file.

#include <filesystem>
#include <functional>
#include <string_view>

namespace g2n::io {

// Writes `content` to `path` atomically. Creates parent directories. Throws std::runtime_error
// naming the path on failure.
void writeFileAtomic(const std::filesystem::path& path, std::string_view content);

// Calls `write_to(tmp_path)` to produce the file, then renames tmp_path over `path`. For writers
// that need a file name (image encoders). The temporary keeps the target's extension.
void writeViaTempFile(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp_path)>& write_to);

// Reads a whole file; throws std::runtime_error naming the path when it cannot be read.
std::string readFile(const std::filesystem::path& path);

}  // namespace g2n::io
