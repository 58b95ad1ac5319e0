// Writing output: files that report a failed write, and folders that appear
// whole or not at all.  Every run folder, seed batch, replay and recording
// is written through a StagedFolder, so an interrupted or failed command
// leaves nothing half-written under the name the user gave.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace murk {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

/// Opens `path` for writing; std::runtime_error "PATH: cannot write" if it cannot.
File OpenForWriting(const std::filesystem::path& path);
/// Writes `text` to `path` and closes it, checking both.
void WriteText(const std::filesystem::path& path, const std::string& text);

/// A folder written under "<path>.partial-<pid>" and renamed to `path` by
/// Commit().  Refused (ConfigError "<option> PATH: already exists (not
/// overwritten)") if `path` exists; removed with everything in it if
/// destroyed before Commit() (an exception on the way).
class StagedFolder {
 public:
  /// `option` names where the path came from in the error, e.g. "--out".
  StagedFolder(const std::filesystem::path& path, const std::string& option);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  /// The constructor's refusal alone, for a command that checks before
  /// expensive work.
  static void RefuseExisting(const std::filesystem::path& path, const std::string& option);

  /// Where to write until Commit().
  const std::filesystem::path& dir() const { return partial_; }
  const std::filesystem::path& path() const { return path_; }
  /// Renames the folder into place; std::runtime_error if that fails.
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path partial_;
  bool committed_{false};
};

}  // namespace murk
