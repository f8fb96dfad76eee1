#pragma once
// Shared by the libFuzzer targets: the input bytes written to a file in a per-process scratch
// folder (the readers take paths), and the rule of every target: a reader either accepts its
// input or throws its own input-error type; anything else (another exception, a crash, a
// sanitizer report) is a bug that libFuzzer reports.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fastwake_fuzz {

inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() / ("fastwake_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `size` bytes to scratch()/name and returns the path.
inline std::filesystem::path put(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path p = scratch() / name;
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}
inline std::filesystem::path put(const std::string& name, const std::string& text) {
  return put(name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

}  // namespace fastwake_fuzz
