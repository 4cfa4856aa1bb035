#include "formats/calibration_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "common/errno_text.h"
#include "formats/errors.h"
#include "formats/rig_file.h"
#include "formats/toml_reader.h"

namespace lippmann::formats {

namespace fs = std::filesystem;

namespace {

// What a calibration can plausibly hold (docs/daemon.md, "Limits"); a value
// beyond is a corrupt or forged file, refused like a malformed one.
constexpr double kMaxTranslationMm = 5000;        // the rig is mounted at the display, not 5 m away
constexpr double kMaxRmsMm = 100;                 // a fit is refused above max_rms_mm (4 mm by default)
constexpr long long kMaxPoints = 100000;          // a session touches a few markers a few times
constexpr long long kMaxSkinSamples = 1LL << 32;  // hand pixels over a session's views

}  // namespace

fs::path calibration_path(const fs::path& state_dir) {
  return state_dir / "calibration.toml";
}

std::string calibration_text(const Calibration& c) {
  std::ostringstream s;
  s.precision(17);
  s << "# The rig-to-display transform fitted by lippmannd's calibration:\n"
    << "# p_display = rotation * p_rig + translation_mm (rotation row-major).\n"
    << "version = 1\n"
    << "rotation = [";
  for (int i = 0; i < 9; ++i) s << (i ? ", " : "") << c.transform.rotation.m[std::size_t(i)];
  s << "]\n"
    << "translation_mm = [" << c.transform.translation_mm.x << ", " << c.transform.translation_mm.y << ", "
    << c.transform.translation_mm.z << "]\n"
    << "rms_mm = " << c.rms_mm << "\n"
    << "points = " << c.points << "\n"
    << "fitted_at = \"" << c.fitted_at << "\"\n";
  if (c.skin) {
    s << "\n# The skin model renewed from the user's hand (full-range YCbCr chroma box).\n"
      << "[skin]\n"
      << "cb = [" << c.skin->cb_min << ", " << c.skin->cb_max << "]\n"
      << "cr = [" << c.skin->cr_min << ", " << c.skin->cr_max << "]\n"
      << "samples = " << c.skin_samples << "\n";
  }
  return s.str();
}

vision::SkinParams skin_with_calibration(vision::SkinParams base, const Calibration& c) {
  if (c.skin) {
    base.cb_min = c.skin->cb_min;
    base.cb_max = c.skin->cb_max;
    base.cr_min = c.skin->cr_min;
    base.cr_max = c.skin->cr_max;
  }
  return base;
}

Calibration read_calibration(const fs::path& file) {
  const toml::table table = formats::parse_toml_file(file);
  formats::TomlReader t(table, file);
  Calibration c;
  c.source = file.string();
  const auto version = t.integer("version");
  if (!version || *version != 1) t.fail("version", "must be 1");
  const auto rot = t.numbers("rotation", 9, 9);
  if (!rot) t.fail("rotation", "is required (9 numbers, row-major)");
  for (std::size_t i = 0; i < 9; ++i) c.transform.rotation.m[i] = (*rot)[i];
  if (const std::string p = calibration::rotation_problem(c.transform.rotation, 1e-6); !p.empty())
    t.fail("rotation", p);
  const auto tr = t.numbers("translation_mm", 3, 3);
  if (!tr) t.fail("translation_mm", "is required ([x, y, z])");
  c.transform.translation_mm = {(*tr)[0], (*tr)[1], (*tr)[2]};
  if (!vision::finite(c.transform.translation_mm)) t.fail("translation_mm", "must be finite");
  if (vision::norm(c.transform.translation_mm) > kMaxTranslationMm)
    t.fail("translation_mm",
           "must be within " + std::to_string(int(kMaxTranslationMm)) + " mm of the display (the rig sits beside it)");
  if (auto v = t.number("rms_mm")) {
    if (!std::isfinite(*v) || *v < 0 || *v > kMaxRmsMm)
      t.fail("rms_mm", "must be a residual between 0 and " + std::to_string(int(kMaxRmsMm)) + " mm");
    c.rms_mm = *v;
  }
  if (auto v = t.integer("points")) {
    if (*v < 0 || *v > kMaxPoints) t.fail("points", "must be between 0 and " + std::to_string(kMaxPoints));
    c.points = int(*v);
  }
  if (auto v = t.string("fitted_at")) {
    // Written back between quotes and shown in status and logs: a time, not text.
    const bool time_like =
        v->size() <= 40 && std::all_of(v->begin(), v->end(), [](char ch) {
          return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == ':' || ch == '.' || ch == '+';
        });
    if (!time_like) t.fail("fitted_at", "must be a UTC time as ISO 8601 (2026-12-13T00:00:00Z)");
    c.fitted_at = *v;
  }
  if (auto skin = t.table("skin")) {
    // Both ranges are required: half a box would silently mix two models.
    if (!skin->numbers("cb", 2, 2)) skin->fail("cb", "is required ([min, max])");
    if (!skin->numbers("cr", 2, 2)) skin->fail("cr", "is required ([min, max])");
    vision::SkinParams box;
    formats::read_skin_box(*skin, box);
    if (auto n = skin->integer("samples")) {
      if (*n < 0 || *n > kMaxSkinSamples)
        skin->fail("samples", "must be between 0 and " + std::to_string(kMaxSkinSamples));
      c.skin_samples = long(*n);
    }
    skin->reject_unknown();
    c.skin = box;
  }
  t.reject_unknown();
  return c;
}

Calibration load_calibration_or_default(const fs::path& file, std::string& warning) {
  warning.clear();
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    warning = file.string() + ": no calibration saved yet; using the default mounting (press recalibrate)";
    return Calibration{};
  }
  try {
    return read_calibration(file);
  } catch (const std::exception& e) {
    warning = std::string(e.what()) + "; using the default mounting (press recalibrate)";
    return Calibration{};
  }
}

namespace {

const char* file_kind(mode_t mode) {
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "of an unknown kind";
}

[[noreturn]] void fail_errno(const std::string& what, const fs::path& p) {
  throw std::runtime_error(p.string() + ": " + what + ": " + errno_text(errno));
}

}  // namespace

void write_file_atomically(const fs::path& file, const std::string& text, MissingDirectory missing) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (missing == MissingDirectory::create) {
    fs::create_directories(dir, ec);
  } else if (!fs::is_directory(dir, ec)) {
    throw std::runtime_error(dir.string() + ": no such directory (it is not created)");
  }
  // An existing target must be a regular file. The rename below replaces
  // the name, not what it points to, but a link or a node at FILE is
  // someone's (root's /dev/null replaced by a PNG): refused, left as it is.
  // Checked on the name itself (lstat), so a link is seen as a link.
  struct stat st {};
  if (::lstat(file.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      throw std::runtime_error(file.string() + ": exists and is " + file_kind(st.st_mode) +
                               ", not a regular file: not replaced");
  } else if (errno != ENOENT) {
    fail_errno("cannot inspect", file);
  }
  const fs::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  // Created, never opened: O_EXCL | O_NOFOLLOW, so a file or a symbolic link
  // planted at the temporary name (it is predictable) is not written through.
  // One left by a killed writer of this PID is removed (unlink removes a
  // link, not what it points to) and the creation tried once more.
  constexpr int flags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  int fd = ::open(tmp.c_str(), flags, 0644);
  if (fd < 0 && errno == EEXIST && ::unlink(tmp.c_str()) == 0) fd = ::open(tmp.c_str(), flags, 0644);
  if (fd < 0) fail_errno("cannot create", tmp);
  // A failure leaves no temporary file behind, and reports the errno it had.
  auto give_up = [&](const char* what) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    errno = e;
    fail_errno(what, tmp);
  };
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) give_up("cannot write");
    p += n;
    left -= std::size_t(n);
  }
  // The data must be on disk before the rename makes it the file, or a power
  // cut could leave the new name pointing at an empty inode.
  if (::fsync(fd) != 0) give_up("cannot fsync");
  ::close(fd);
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    errno = e;
    fail_errno("cannot rename into place", file);
  }
  // And the rename itself must reach the disk: fsync the directory.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) fail_errno("cannot open directory", dir);
  const int rc = ::fsync(dfd);
  ::close(dfd);
  if (rc != 0) fail_errno("cannot fsync directory", dir);
}

std::size_t remove_stale_temporaries(const fs::path& file) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const std::string prefix = file.filename().string() + ".tmp.";
  std::size_t removed = 0;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;  // not a PID (Linux's are below 2^22): not ours to remove
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec) || it->is_symlink(type_ec)) continue;
    const auto pid = static_cast<pid_t>(std::stol(digits));
    // kill(pid, 0): ESRCH = no such process; EPERM = alive, another user's.
    const bool dead = pid <= 0 || (::kill(pid, 0) != 0 && errno == ESRCH);
    if (!dead && pid != ::getpid()) continue;
    std::error_code rm_ec;
    if (fs::remove(it->path(), rm_ec)) ++removed;
  }
  return removed;
}

void save_calibration(const fs::path& file, const Calibration& c) {
  write_file_atomically(file, calibration_text(c));
}

}  // namespace lippmann::formats
