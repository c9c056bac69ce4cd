// Atomic output: write to a temporary file beside the target, then rename it into place, so a
// failed or killed run leaves either the old file or none, never a partial one.
#pragma once

#include <memory>
#include <string>
#include <vector>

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
    friend class OutputGroup;
    AtomicOutput() = default;  // an OutputGroup's holder of a checked file
    void rename_into_place();
    std::string final_, temp_;
    int fd_ = -1;
    bool committed_ = false;
};

// A run's outputs committed together: while an OutputGroup lives on this thread, each
// AtomicOutput's commit() checks and fsyncs its file but leaves the rename to the group's
// commit(), which moves them all into place at the end. A run that fails before then leaves
// none of its outputs (and the old files where there were). Groups nest: an inner group's
// commits wait for the outermost's.
class OutputGroup {
public:
    OutputGroup();
    ~OutputGroup();  // removes the temporaries of a group that was not committed
    OutputGroup(const OutputGroup&) = delete;
    OutputGroup& operator=(const OutputGroup&) = delete;
    void commit();
    // Takes a checked output whose rename waits for this group (AtomicOutput::commit).
    void hold(AtomicOutput&& out);

private:
    OutputGroup* outer_ = nullptr;
    std::vector<std::unique_ptr<AtomicOutput>> held_;
};

// Checks an output path before any work: its folder is made when it is missing (an InputError
// names the folder when it cannot be), and with `formats` its extension must be one of them
// (an InputError names the path, the extension found and the ones expected). `what` names the
// output in messages ("image", "report").
void prepare_output(const std::string& path, const std::string& what,
                    const std::vector<std::string>& formats = {});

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
