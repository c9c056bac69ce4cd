#include "io/cairo_file.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/cairo_status.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>

namespace isoink {

void write_cairo_file(const std::string& path, int width, int height,
                      const std::function<void(cairo_t*)>& draw, const std::string& what) {
    const std::string ext = file_extension(path);
    if (ext != ".png" && ext != ".svg" && ext != ".pdf")
        throw InputError(path + ": " + what + " is written as .png, .svg or .pdf");
    AtomicOutput out(path);
    cairo_surface_t* surface =
        ext == ".png"   ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)
        : ext == ".svg" ? cairo_svg_surface_create(out.temp_path().c_str(), width, height)
                        : cairo_pdf_surface_create(out.temp_path().c_str(), width, height);
    if (ext == ".svg") cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PX);
    cairo_t* cr = cairo_create(surface);
    draw_and_destroy(cr, surface, draw, what);
    cairo_status_t st = CAIRO_STATUS_SUCCESS;
    if (ext == ".png") st = cairo_surface_write_to_png(surface, out.temp_path().c_str());
    cairo_surface_finish(surface);
    if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (st != CAIRO_STATUS_SUCCESS)
        throw InputError(path + ": cairo failed to write: " + cairo_status_to_string(st));
    out.commit();
}

}  // namespace isoink
