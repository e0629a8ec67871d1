// atomic_file.hpp: the end of every atomic write (summary, tables, XDMF, snapshots, checkpoints):
// the temporary file's name, its fsync, the rename over the target and the fsync of the folder,
// and the removal of temporary files that killed runs left behind.
//
// Why both fsyncs: rename() is atomic for other processes, not across a power loss. Without
// fsync(tmp) before it, the file system may persist the rename before the data, and a crash
// leaves a truncated file where the good previous one was; without fsync(folder) after it, the
// rename itself may be lost (the previous file comes back, which is safe but stale).
#pragma once
#include <string>
#include <vector>

namespace spoutflow {

// `<path>.tmp.<pid>` for this process; remove_stale_temporaries() matches this naming.
std::string temporary_name(const std::string& path);

// fsync(2) of a file or folder (opened read-only); throws IoError naming it on failure. A
// folder whose file system cannot sync folders (EINVAL) is accepted.
void sync_path(const std::string& path);

// fsync(tmp), rename(tmp, path), fsync(folder of path). When the sync or the rename fails, tmp
// is removed, `path` is left as it was, and IoError names the file.
void replace_durably(const std::string& tmp, const std::string& path);

// Removes the temporary files in `dir` (not below) that spoutflow writes (`<name>.<h5|xdmf|json|
// csv>.tmp.<pid>`) and whose process no longer exists (kill(pid, 0) fails with ESRCH); a file of a
// live process, or of a process of another user, is kept. Returns the paths removed.
std::vector<std::string> remove_stale_temporaries(const std::string& dir);

}  // namespace spoutflow
