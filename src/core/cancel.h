// A request to stop long work, from whoever asked for it (the Python module's Ctrl-C, a batch
// job's time limit, a viewer whose newer view makes a frame stale), checked by the work at every
// stage boundary and inside its long loops (a tile of the raycast, a slab of marching cubes, a
// batch of line cells or seeds, a group of stroke centres). One token per piece of work; any
// thread may cancel it.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>

namespace isoink {

// Thrown by CancelToken::check once the token is cancelled; the work unwinds with it (TBB
// carries it out of parallel loops) and whoever cancelled catches it.
class Cancelled : public std::runtime_error {
public:
    explicit Cancelled(const std::string& why) : std::runtime_error(why) {}
};

class CancelToken {
public:
    // `why` is the message the Cancelled carries ("interrupted", "over the job's time limit").
    void cancel(const char* why = "cancelled") {
        why_.store(why, std::memory_order_relaxed);
        flag_.store(true, std::memory_order_release);
    }
    bool cancelled() const { return flag_.load(std::memory_order_acquire); }
    void check() const {
        if (cancelled()) throw Cancelled(why_.load(std::memory_order_relaxed));
    }

private:
    std::atomic<bool> flag_{false};
    std::atomic<const char*> why_{"cancelled"};
};

// For work that may be given no token.
inline void check_cancel(const CancelToken* token) {
    if (token) token->check();
}

}  // namespace isoink
