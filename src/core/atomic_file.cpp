#include "core/atomic_file.h"

#include "core/error.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace isoink {
namespace fs = std::filesystem;

std::string file_extension(const std::string& path) {
    std::string name = fs::path(path).filename().string();
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    for (const char* compound : {".nii.gz", ".raw.gz", ".tar.gz"}) {
        const std::string c(compound);
        if (name.size() > c.size() && name.compare(name.size() - c.size(), c.size(), c) == 0)
            return c;
    }
    const auto dot = name.rfind('.');
    if (dot == std::string::npos || dot == 0) return "";
    return name.substr(dot);
}

namespace {

// A temporary file is ".STEM.tmp-HOST-PID-RANDOM.EXT" beside the target.
struct TempName {
    fs::path dir;
    std::string prefix, ext;  // ".STEM.tmp-" and ".EXT"
};
TempName temp_name(const std::string& final_path) {
    const fs::path p(final_path);
    const std::string ext = file_extension(final_path);
    std::string stem = p.filename().string();
    stem = stem.substr(0, stem.size() - ext.size());
    return {p.has_parent_path() ? p.parent_path() : fs::path("."), "." + stem + ".tmp-", ext};
}

// The host's name in characters safe in a file name, at most 32 of them.
std::string host_tag() {
    char name[256] = "";
    if (gethostname(name, sizeof name - 1) != 0 || !name[0]) return "host";
    std::string out;
    for (const char* c = name; *c && out.size() < 32; ++c)
        out += std::isalnum(static_cast<unsigned char>(*c)) || *c == '-' ? *c : '_';
    return out;
}

// 64 random bits in hex, from the kernel (no seed to share between processes or hosts).
std::string random_tag() {
    std::uint64_t r = 0;
    if (getrandom(&r, sizeof r, 0) != ssize_t(sizeof r)) {
        static std::atomic<std::uint64_t> counter{0};
        r = std::uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()) * 31 +
            counter++;
    }
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(r));
    return hex;
}

// A test hook, to kill the process at each point of an output sequence:
// ISOINK_TEST_KILL_BEFORE_COMMIT=N sends SIGKILL just before the N-th commit's rename.
void maybe_killed_before_commit() {
    static const long target = [] {
        const char* v = std::getenv("ISOINK_TEST_KILL_BEFORE_COMMIT");
        return v ? std::strtol(v, nullptr, 10) : 0L;
    }();
    static std::atomic<long> commits{0};
    if (target > 0 && ++commits == target) raise(SIGKILL);
}

}  // namespace

AtomicOutput::AtomicOutput(const std::string& final_path) : final_(final_path) {
    const TempName t = temp_name(final_path);
    if (!fs::is_directory(t.dir))
        throw InputError(final_path + ": the folder " + t.dir.string() + " does not exist");
    static const std::string host = host_tag();
    for (int attempt = 0; attempt < 8 && fd_ < 0; ++attempt) {
        temp_ = (t.dir /
                 (t.prefix + host + "-" + std::to_string(getpid()) + "-" + random_tag() + t.ext))
                    .string();
        fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd_ < 0 && errno != EEXIST)
            throw InputError(final_path + ": cannot create a file in " + t.dir.string() + ": " +
                             std::strerror(errno));
    }
    if (fd_ < 0) throw InputError(final_path + ": cannot find a free temporary name");
    // Held until this object goes: a file nobody holds locked is a killed writer's.
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        ::close(fd_);
        std::remove(temp_.c_str());
        throw InputError(final_path + ": cannot lock its temporary file: " + std::strerror(err));
    }
}

int remove_stale_temps(const std::string& final_path) {
    const TempName t = temp_name(final_path);
    std::error_code ec;
    int removed = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(t.dir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.size() < t.prefix.size() + t.ext.size() ||
            name.compare(0, t.prefix.size(), t.prefix) != 0 ||
            name.compare(name.size() - t.ext.size(), t.ext.size(), t.ext) != 0)
            continue;
        const std::string middle =
            name.substr(t.prefix.size(), name.size() - t.prefix.size() - t.ext.size());
        if (middle.empty() || middle.find('-') == std::string::npos ||
            middle.find_first_of("./") != std::string::npos)
            continue;
        // A live writer holds its file locked (flock, which NFS carries between hosts too).
        const int fd = ::open(e.path().c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
        if (fd < 0) continue;
        struct stat st {};
        const bool stale =
            fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && flock(fd, LOCK_EX | LOCK_NB) == 0;
        if (stale && fs::remove(e.path(), ec)) ++removed;
        ::close(fd);
    }
    return removed;
}

AtomicOutput::~AtomicOutput() {
    if (!committed_) std::remove(temp_.c_str());
    if (fd_ >= 0) ::close(fd_);
}

void write_text_file(const std::string& path, const std::string& text) {
    AtomicOutput out(path);
    const char* p = text.data();
    std::size_t left = text.size();
    while (left > 0) {
        const ssize_t n = ::write(out.fd(), p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw InputError(path + ": could not write: " + std::strerror(errno));
        p += n;
        left -= std::size_t(n);
    }
    out.commit();
}

namespace {
thread_local OutputGroup* current_group = nullptr;
}

OutputGroup::OutputGroup() : outer_(current_group) { current_group = this; }

OutputGroup::~OutputGroup() { current_group = outer_; }

void OutputGroup::hold(AtomicOutput&& out) {
    std::unique_ptr<AtomicOutput> held(new AtomicOutput());
    std::swap(held->final_, out.final_);
    std::swap(held->temp_, out.temp_);
    std::swap(held->fd_, out.fd_);
    out.committed_ = true;  // the file is the group's now
    held_.push_back(std::move(held));
}

void OutputGroup::commit() {
    if (outer_) {
        for (auto& h : held_) outer_->held_.push_back(std::move(h));
        held_.clear();
        return;
    }
    // Nothing is moved unless every target can take its file.
    for (auto& h : held_)
        if (fs::is_directory(h->final_))
            throw InputError(h->final_ +
                             ": a folder has that name; none of the run's outputs "
                             "were moved into place");
    for (auto& h : held_) h->rename_into_place();
    held_.clear();
}

void prepare_output(const std::string& path, const std::string& what,
                    const std::vector<std::string>& formats) {
    if (!formats.empty()) {
        const std::string ext = file_extension(path);
        if (std::find(formats.begin(), formats.end(), ext) == formats.end()) {
            std::string list;
            for (std::size_t i = 0; i < formats.size(); ++i)
                list += (i == 0 ? "" : i + 1 == formats.size() ? " or " : ", ") + formats[i];
            throw InputError(path + ": " + what + ": " +
                             (ext.empty() ? std::string("no extension to say its format")
                                          : "unknown format '" + ext + "'") +
                             "; expected " + list);
        }
    }
    if (fs::is_directory(path))
        throw InputError(path + ": " + what + ": a folder has that name; expected a file");
    const fs::path folder = fs::path(path).parent_path();
    std::error_code ec;
    if (!folder.empty() && !fs::is_directory(folder) && !fs::create_directories(folder, ec) && ec)
        throw InputError(path + ": cannot make the folder " + folder.string() + " for the " + what +
                         ": " + ec.message());
}

void AtomicOutput::commit() {
    struct stat held {
    }, named{};
    if (fstat(fd_, &held) != 0 || lstat(temp_.c_str(), &named) != 0 || !S_ISREG(named.st_mode) ||
        held.st_ino != named.st_ino || held.st_dev != named.st_dev)
        throw InputError(final_ + ": its temporary file " + temp_ +
                         " was removed or replaced while it was written; nothing was moved into "
                         "place");
    // fsync covers what every descriptor of the file wrote; ENOSPC and EIO surface here.
    if (fsync(fd_) != 0)
        throw InputError(final_ + ": could not write it out: " + std::strerror(errno));
    if (current_group) return current_group->hold(std::move(*this));
    rename_into_place();
}

void AtomicOutput::rename_into_place() {
    maybe_killed_before_commit();
    if (std::rename(temp_.c_str(), final_.c_str()) != 0)
        throw InputError(final_ +
                         ": could not move the finished file into place: " + std::strerror(errno));
    committed_ = true;
    // The rename itself is made durable by syncing the folder (not every file system can).
    const fs::path dir =
        fs::path(final_).has_parent_path() ? fs::path(final_).parent_path() : fs::path(".");
    const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d >= 0) {
        fsync(d);
        ::close(d);
    }
}

}  // namespace isoink
