#pragma once
/// One writer per output folder, and a commit of the whole folder at once.
///
/// A writer (`cellmap run`, `import`, `simulate`) makes an OutputFolder before it writes anything:
///  1. it takes an exclusive flock on the lock file `.<name>.lock` beside the folder (`out/.default
///     .lock` for `out/default`; never deleted, so there is no race between removing and taking
///     it). Another process holding it stops this one at once: "out/default is being written by
///     process 1234", exit 3, nothing written. The kernel drops the lock of a process that dies,
///     so a killed writer's lock is simply taken by the next one;
///  2. holding the lock, it repairs what a killed writer left: an interrupted two-rename commit
///     (step 4 of the fallback below) is undone, and stale staging folders — of dead processes,
///     since none other can hold the lock — are removed;
///  3. it makes the empty staging folder `.<name>.staging-<pid>` beside the folder, where the new
///     folder is built.
/// commit() then makes the staging folder the output folder:
///  1. the old folder's files that the new one does not hold (the user's own, other configs'
///     outputs) are carried over as hard links (copies where the file system has none), unless
///     the writer replaces the whole folder (OldFiles::Drop);
///  2. `manifest.json` lists every file: name, size, SHA-256 (where asked for);
///  3. every new file and folder is flushed to the disk (fsync);
///  4. one renameat2(RENAME_EXCHANGE) swaps the staging folder and the output folder: readers see
///     the old set or the new one, never a mix. Where the file system refuses the exchange, two
///     renames (the old folder to `.<name>.old-<pid>`, the staging folder into place) do it; a
///     writer killed between them leaves no output folder, and the next writer puts the old one
///     back before anything else;
///  5. the old folder, now at the staging path, is removed (a writer killed before that leaves a
///     stale staging folder, removed by the next one).
/// An OutputFolder destroyed without commit() removes its staging folder: the output folder is as
/// it was. Test hooks: CELLMAP_TEST_COMMIT_STOP=k kills the process (SIGKILL) at commit step k
/// (1-6: kept, manifest, flushed, swapped or old moved aside, new moved in, old removed);
/// CELLMAP_TEST_COMMIT_FALLBACK=1 uses the two renames instead of the exchange.
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace cellmap {

/// What a commit does with the old folder's files that the new folder does not hold.
enum class OldFiles {
  Keep,  ///< carried over: the user's own files, other configs' outputs survive
  Drop,  ///< gone with the old folder (`import --force` replaces a whole dataset)
};

struct OutputFolderOptions {
  OldFiles old_files = OldFiles::Keep;
  /// Names in the old folder's top level that are never carried over (a failed run's report).
  std::set<std::string> never_kept;
  bool manifest = false;  ///< write manifest.json
};

/// One file of a manifest.
struct ManifestEntry {
  std::string name;  ///< relative to the folder, '/'-separated
  std::uintmax_t size = 0;
  std::string sha256;  ///< hex
  bool kept = false;   ///< carried over from the old folder
};

/// The manifest's file name in a committed folder.
inline constexpr const char* kManifestName = "manifest.json";

class OutputFolder {
 public:
  /// Takes the lock, repairs what a killed writer left and makes the staging folder (see above).
  /// Throws OutputError "DIR is being written by process N" if another process holds the lock, an
  /// OutputError with errno's words if the lock, the parent folder or the staging folder cannot
  /// be made, and ConfigError if `folder` is a file, the root, or holds the current folder (which
  /// the commit would pull away from under it).
  explicit OutputFolder(const std::filesystem::path& folder, OutputFolderOptions options = {});
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  /// The output folder as given (for messages) and where the new one is built.
  [[nodiscard]] const std::filesystem::path& folder() const { return given_; }
  [[nodiscard]] const std::filesystem::path& staging() const { return staging_; }

  /// Commits the staging folder (steps 1-5 above) and returns the manifest's entries (also when
  /// no manifest file is written). Throws OutputError naming the path and errno's words; the
  /// output folder then is as it was.
  std::vector<ManifestEntry> commit();

  /// `text` (an error message) with the staging folder's path replaced by the output folder's:
  /// the user never sees the staging folder.
  [[nodiscard]] std::string inOutputTerms(std::string text) const;

  /// Removes the staging folder now (as the destructor would), e.g. to free the space of a run
  /// that failed on a full disk before its report is written; the lock stays held.
  void discard();

 private:
  void recover();

  std::filesystem::path given_;   ///< as the caller named it
  std::filesystem::path folder_;  ///< absolute, symlinks resolved
  std::filesystem::path staging_;
  std::filesystem::path lock_file_;
  OutputFolderOptions options_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

/// The lock file of an output folder: `.<name>.lock` beside it.
[[nodiscard]] std::filesystem::path lockFileOf(const std::filesystem::path& folder);

/// The SHA-256 of a file's bytes, in hex; throws an InputError naming the file if it cannot be
/// read.
[[nodiscard]] std::string sha256OfFile(const std::filesystem::path& file);

}  // namespace cellmap
