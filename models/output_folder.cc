#include "models/output_folder.h"

#include <unistd.h>

#include <stdexcept>
#include <system_error>

#include "models/params.h"

namespace murk {
namespace fs = std::filesystem;

File OpenForWriting(const fs::path& path) {
  File f(std::fopen(path.c_str(), "w"));
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
  return f;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  const bool ok = f && std::fputs(text.c_str(), f) >= 0;
  if (!f || std::fclose(f) != 0 || !ok) throw std::runtime_error(path.string() + ": cannot write");
}

StagedFolder::StagedFolder(const fs::path& path, const std::string& option)
    : path_(path), partial_(path.string() + ".partial-" + std::to_string(::getpid())) {
  RefuseExisting(path_, option);
  std::error_code ec;
  fs::remove_all(partial_, ec);  // a leftover of this pid's earlier attempt
  if (!fs::create_directories(partial_, ec) && ec)
    throw std::runtime_error(partial_.string() + ": cannot create: " + ec.message());
}

void StagedFolder::RefuseExisting(const fs::path& path, const std::string& option) {
  if (fs::exists(path)) throw ConfigError(option + " " + path.string() + ": already exists (not overwritten)");
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

void StagedFolder::Commit() {
  std::error_code ec;
  fs::rename(partial_, path_, ec);
  if (ec) throw std::runtime_error(path_.string() + ": cannot move " + partial_.string() + " into place: " + ec.message());
  committed_ = true;
}

}  // namespace murk
