// cairo's errors are sticky: once a context fails (text that is not UTF-8, say) it draws nothing
// more and says so only when asked. Every drawing ends through this, so a failure is an error
// that names what was being drawn, not a silent blank.
#pragma once

#include "core/error.h"

#include <cairo.h>

#include <string>

namespace isoink {

// Destroys the context; throws InputError "what: cairo: <reason>" when it had failed.
inline void destroy_checked(cairo_t* cr, const std::string& what) {
    const cairo_status_t st = cairo_status(cr);
    cairo_destroy(cr);
    if (st != CAIRO_STATUS_SUCCESS)
        throw InputError(what + ": cairo could not draw it: " + cairo_status_to_string(st));
}

// Runs `draw` on `cr`, then destroys it checked; on any failure destroys `surface` too and
// rethrows (on success the caller still owns the surface).
template <class Draw>
void draw_and_destroy(cairo_t* cr, cairo_surface_t* surface, const Draw& draw,
                      const std::string& what) {
    try {
        draw(cr);
    } catch (...) {
        cairo_destroy(cr);
        cairo_surface_destroy(surface);
        throw;
    }
    try {
        destroy_checked(cr, what);
    } catch (...) {
        cairo_surface_destroy(surface);
        throw;
    }
}

}  // namespace isoink
