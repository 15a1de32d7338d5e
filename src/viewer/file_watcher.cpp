#include "viewer/file_watcher.h"

#include <system_error>

namespace raymarch::viewer {

FileWatcher::FileWatcher(std::vector<std::string> paths) { watch(std::move(paths)); }

void FileWatcher::watch(std::vector<std::string> paths) {
  paths_ = std::move(paths);
  stamps_.clear();
  for (const std::string& path : paths_) stamps_.push_back(stampOf(path));
}

bool FileWatcher::poll() {
  bool changed = false;
  for (size_t i = 0; i < paths_.size(); ++i) {
    const Stamp now = stampOf(paths_[i]);
    if (!(now == stamps_[i])) {
      stamps_[i] = now;
      changed = true;
    }
  }
  return changed;
}

FileWatcher::Stamp FileWatcher::stampOf(const std::string& path) {
  std::error_code error;
  Stamp stamp;
  stamp.modified = std::filesystem::last_write_time(path, error);
  if (error) return {};
  stamp.size = std::filesystem::file_size(path, error);
  if (error) return {};
  stamp.exists = true;
  return stamp;
}

}  // namespace raymarch::viewer
