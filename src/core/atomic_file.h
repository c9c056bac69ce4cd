// Atomic output: write to a temporary file beside the target, then rename it into place, so a
// failed or killed run leaves either the old file or none, never a partial one.
#pragma once

#include <string>

namespace isoink {

class AtomicOutput {
public:
    // Throws InputError when the target's folder does not exist.
    explicit AtomicOutput(const std::string& final_path);
    ~AtomicOutput();  // removes the temporary file unless commit() succeeded
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    // Hidden file in the same folder, ending in the target's extension so writers that choose
    // a format by extension still do.
    const std::string& temp_path() const { return temp_; }
    const std::string& final_path() const { return final_; }
    void commit();

private:
    std::string final_, temp_;
    bool committed_ = false;
};

// Removes the temporary files an AtomicOutput of `final_path` left when its process was killed
// (those named for a process that no longer runs); returns how many.
int remove_stale_temps(const std::string& final_path);

// Writes `text` to `path` through an AtomicOutput. Throws InputError naming the path on failure.
void write_text_file(const std::string& path, const std::string& text);

// The extension of a path in lower case, with compound ".nii.gz" kept whole: ".png", ".nii.gz".
std::string file_extension(const std::string& path);

}  // namespace isoink
