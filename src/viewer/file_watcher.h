// Watches files for changes by polling their modification time and size: portable, and
// robust to editors that save by writing a new file and renaming it over the old one.
//
//   raymarch::viewer::FileWatcher watcher({"scenes/thesis.json"});
//   if (watcher.poll()) reload();  // true once per change
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace raymarch::viewer {

class FileWatcher {
 public:
  FileWatcher() = default;
  explicit FileWatcher(std::vector<std::string> paths);

  // Replaces the watched set; the current state of each file becomes the baseline.
  void watch(std::vector<std::string> paths);
  const std::vector<std::string>& paths() const { return paths_; }

  // True if any watched file changed (or appeared, or vanished) since the last poll.
  bool poll();

 private:
  struct Stamp {
    bool exists = false;
    std::filesystem::file_time_type modified{};
    std::uintmax_t size = 0;
    bool operator==(const Stamp&) const = default;
  };
  static Stamp stampOf(const std::string& path);

  std::vector<std::string> paths_;
  std::vector<Stamp> stamps_;
};

}  // namespace raymarch::viewer
