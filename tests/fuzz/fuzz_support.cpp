#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/fuzz/fuzz_targets.hpp"

namespace gyrocal::fuzz {

const std::string& scratch_dir() {
  // Never destroyed: the exit handler that removes the directory runs after static destructors.
  static const std::string* const dir = [] {
    // Memory-backed where the machine has it: the targets write their input every run.
    const std::string base = std::filesystem::exists("/dev/shm")
                                 ? std::string("/dev/shm")
                                 : std::filesystem::temp_directory_path().string();
    std::string pattern = base + "/gyrocal-fuzz-XXXXXX";
    const char* made = ::mkdtemp(pattern.data());
    if (!made) std::abort();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return new std::string(made);
  }();
  return *dir;
}

std::string scratch_file(const std::string& name, std::string_view content) {
  const std::string path = scratch_dir() + "/" + name;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  if (!out) std::abort();
  return path;
}

}  // namespace gyrocal::fuzz
