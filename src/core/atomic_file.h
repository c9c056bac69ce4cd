// Atomic output: write to a temporary file beside the target, then rename it into place, so a
// failed or killed run leaves either the old file or none, never a partial one.
#pragma once

#include <string>

namespace isoink {

class AtomicOutput {
public:
    // Creates the temporary file ".STEM.tmp-HOST-PID-RANDOM.EXT" beside the target with O_EXCL
    // and O_NOFOLLOW (a name no other process, host or PID namespace holds, and never through a
    // link planted there) and holds an flock on it while this object lives, which is how
    // remove_stale_temps tells a live writer's file from a killed one's. Throws InputError when
    // the target's folder does not exist or the file cannot be made.
    explicit AtomicOutput(const std::string& final_path);
    ~AtomicOutput();  // removes the temporary file unless commit() succeeded
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    // Hidden file in the same folder, ending in the target's extension so writers that choose
    // a format by extension still do. Writers open it by name and must close it before commit.
    const std::string& temp_path() const { return temp_; }
    const std::string& final_path() const { return final_; }
    // The temporary file, open for writing (for writers that can take a descriptor).
    int fd() const { return fd_; }
    // Checks that the temporary file is still the regular file made above (not replaced, not a
    // link), fsyncs it (a full disk or an I/O error is reported here, not lost), renames it onto
    // the target and fsyncs the folder. Throws InputError naming the target on any failure.
    void commit();

private:
    std::string final_, temp_;
    int fd_ = -1;
    bool committed_ = false;
};

// Removes the temporary files that AtomicOutputs of `final_path` left when their process was
// killed: those no live AtomicOutput holds locked, whatever host or PID namespace made them
// (and the older ".STEM.tmp-PID-N.EXT" names too). Returns how many.
int remove_stale_temps(const std::string& final_path);

// Writes `text` to `path` through an AtomicOutput, every write and the fsync checked. Throws
// InputError naming the path on failure (the old file, if any, stays).
void write_text_file(const std::string& path, const std::string& text);

// The extension of a path in lower case, with compound ".nii.gz" kept whole: ".png", ".nii.gz".
std::string file_extension(const std::string& path);

}  // namespace isoink
