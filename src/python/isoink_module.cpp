// The Python module `isoink` (pybind11): numpy volumes in, scenes as dicts in the shape of the
// JSON scene, images and lines out as numpy arrays. The scene model, its checks and its messages
// are the command line's; a volume passed by name stands for the scene's entry of that name.
#include "core/cancel.h"
#include "core/error.h"
#include "core/simd.h"
#include "figure/figure_scene.h"
#include "io/image_reader.h"
#include "io/report.h"
#include "pipeline/plan_dvh.h"
#include "pipeline/render_pipeline.h"
#include "pipeline/scene_volumes.h"
#include "pipeline/view_sheet.h"
#include "scene/scene.h"
#include "volume/volume.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <future>
#include <memory>
#include <string>
#include <thread>

namespace py = pybind11;
using isoink::json;

namespace {

struct PyVolume {
    std::shared_ptr<const isoink::Volume> volume;
    bool writeable = true;  // false: over a read-only array, whose view stays read-only
};

isoink::SampleType sample_type_of(const py::dtype& d) {
    using isoink::SampleType;
    const char kind = d.kind();
    const auto size = d.itemsize();
    if (kind == 'u' && size == 1) return SampleType::uint8;
    if (kind == 'i' && size == 1) return SampleType::int8;
    if (kind == 'u' && size == 2) return SampleType::uint16;
    if (kind == 'i' && size == 2) return SampleType::int16;
    if (kind == 'u' && size == 4) return SampleType::uint32;
    if (kind == 'i' && size == 4) return SampleType::int32;
    if (kind == 'f' && size == 4) return SampleType::float32;
    if (kind == 'f' && size == 8) return SampleType::float64;
    throw py::type_error("isoink.Volume: samples of dtype " + d.attr("name").cast<std::string>() +
                         " are not read; expected uint8, int8, uint16, int16, uint32, int32, "
                         "float32 or float64 (convert with array.astype(numpy.float32))");
}

isoink::vec3 triple(const py::object& o, const char* what) {
    const auto v = o.cast<std::vector<double>>();
    if (v.size() != 3) throw py::value_error(std::string("isoink.Volume: ") + what + ": 3 numbers");
    return {v[0], v[1], v[2]};
}

// A numpy array as a Volume. C order is array[z, y, x], Fortran order array[x, y, z]: either way
// x varies fastest in memory and the samples are shared, not copied (the array is kept alive).
// Any other layout (a strided view, say) is copied into C order, as documented.
PyVolume make_volume(py::array array, const py::object& spacing, const py::object& origin) {
    if (array.ndim() != 3)
        throw py::value_error("isoink.Volume: expected a 3-D array, found " +
                              std::to_string(array.ndim()) + " dimensions");
    const isoink::SampleType type = sample_type_of(array.dtype());
    // Samples in another byte order, or not aligned for their type, are copied into native,
    // aligned ones (numpy's astype); so is any layout other than C or Fortran order.
    const py::object flags = array.attr("flags");
    if (!array.dtype().attr("isnative").cast<bool>() || !flags.attr("aligned").cast<bool>())
        array = array.attr("astype")(array.dtype().attr("newbyteorder")("="), "C");
    const bool c_order = array.flags() & py::array::c_style;
    const bool f_order = array.flags() & py::array::f_style;
    if (!c_order && !f_order) {
        array = py::array::ensure(array, py::array::c_style);
        if (!array) throw py::error_already_set();
    }
    const bool as_c = (array.flags() & py::array::c_style) != 0;
    isoink::Grid grid;
    for (int a = 0; a < 3; ++a) {
        const auto n = array.shape(as_c ? 2 - a : a);
        if (n < 2 || n > (1 << 20))
            throw py::value_error("isoink.Volume: each axis needs 2 … 2²⁰ samples, found " +
                                  std::to_string(n));
        grid.dims[a] = int(n);
    }
    grid.spacing = triple(spacing, "spacing");
    grid.origin = triple(origin, "origin");
    try {
        isoink::check_grid(grid, "isoink.Volume");
    } catch (const isoink::InputError& e) {
        throw py::value_error(e.what());
    }
    // The array stays alive while any Volume shares its samples.
    auto keep = new py::array(array);
    // Read-only arrays are welcome: isoink never writes a caller's samples.
    std::shared_ptr<void> samples(const_cast<void*>(array.data()), [keep](void*) {
        py::gil_scoped_acquire gil;
        delete keep;
    });
    auto v = std::make_shared<isoink::Volume>(grid, type, std::move(samples));
    v->source = "a numpy array";
    return {std::move(v), flags.attr("writeable").cast<bool>()};
}

py::array volume_array(const PyVolume& v, py::object self) {
    const isoink::Volume& vol = *v.volume;
    const std::size_t item = isoink::sample_size(vol.type());
    const isoink::ivec3 d = vol.dims();
    static const char* formats[] = {"B", "b", "H", "h", "I", "i", "f", "d"};
    const py::dtype dtype(formats[int(vol.type())]);
    const std::vector<py::ssize_t> shape{d.z, d.y, d.x};
    const std::vector<py::ssize_t> strides{py::ssize_t(item) * d.x * d.y, py::ssize_t(item) * d.x,
                                           py::ssize_t(item)};
    // A view of the samples, kept alive by the Volume object it came from.
    py::array view(dtype, shape, strides, vol.data(), self);
    if (!v.writeable) view.attr("flags").attr("writeable") = false;
    return view;
}

// The path ("surfaces[0].isovalue") of the first float in a dict or list that is NaN or
// infinite, or "": json.dumps would write it as NaN or Infinity, which is not JSON.
std::string non_finite_path(const py::handle& h, const std::string& path) {
    if (py::isinstance<py::float_>(h)) return std::isfinite(h.cast<double>()) ? "" : path;
    if (py::isinstance<py::dict>(h))
        for (const auto& [k, v] : h.cast<py::dict>()) {
            const std::string key = py::str(k).cast<std::string>();
            const std::string found = non_finite_path(v, path.empty() ? key : path + "." + key);
            if (!found.empty()) return found;
        }
    if (py::isinstance<py::list>(h) || py::isinstance<py::tuple>(h)) {
        std::size_t i = 0;
        for (const py::handle v : h) {
            const std::string found = non_finite_path(v, path + "[" + std::to_string(i++) + "]");
            if (!found.empty()) return found;
        }
    }
    return "";
}

// The scene as text: a string as given, a dict (or anything json.dumps takes) as it writes it.
std::string scene_text(const py::handle& scene) {
    if (py::isinstance<py::str>(scene)) return scene.cast<std::string>();
    const std::string bad = non_finite_path(scene, "");
    if (!bad.empty())
        throw isoink::InputError("scene: " + bad +
                                 ": expected a finite number, found NaN or infinity");
    const py::module_ pyjson = py::module_::import("json");
    return pyjson.attr("dumps")(scene).cast<std::string>();
}

isoink::ProvidedVolumes provided_of(const py::dict& volumes) {
    isoink::ProvidedVolumes out;
    for (const auto& [k, v] : volumes) {
        const std::string name = k.cast<std::string>();
        if (!py::isinstance<PyVolume>(v))
            throw py::type_error("volumes['" + name +
                                 "']: expected an isoink.Volume (isoink.Volume(array, spacing=…))");
        out[name] = v.cast<const PyVolume&>().volume;
    }
    return out;
}

// Runs `work(token)` with the GIL released on a worker thread while this thread, the
// interpreter's, checks for Ctrl-C every 50 ms; an interrupt cancels the token, which the
// pipeline checks at every stage boundary and inside its long loops.
template <class F>
auto interruptible(int threads, F&& work) {
    isoink::CancelToken token;
    using R = decltype(work(token));
    std::future<R> result;
    {
        py::gil_scoped_release release;
        result = std::async(std::launch::async, [&]() -> R {
            std::unique_ptr<tbb::global_control> limit;
            if (threads > 0)
                limit = std::make_unique<tbb::global_control>(
                    tbb::global_control::max_allowed_parallelism, std::size_t(threads));
            return work(token);
        });
        while (result.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() != 0) token.cancel("interrupted");
        }
    }
    if (token.cancelled()) {
        try {
            result.get();
        } catch (const isoink::Cancelled&) {
        }
        throw py::error_already_set();  // the KeyboardInterrupt PyErr_CheckSignals raised
    }
    return result.get();
}

isoink::RenderProducts products_of(const isoink::Scene& s, int threads, bool lines_only) {
    if (s.animation.frames > 0)
        throw isoink::InputError(s.path + ": an animation; isoink renders stills");
    return interruptible(threads, [&](const isoink::CancelToken& token) {
        isoink::Report report;
        isoink::PipelineOptions options;
        options.lines_only = lines_only;
        options.cancel = &token;
        return isoink::render_products(s, report, options);
    });
}

// The image of a still, or of a sheet of views (its page).
isoink::Film film_of(const isoink::Scene& s, int threads) {
    if (s.sheet.views.empty()) return std::move(products_of(s, threads, false).film);
    return interruptible(threads, [&](const isoink::CancelToken& token) {
        isoink::Report report;
        isoink::PipelineOptions options;
        options.cancel = &token;
        return isoink::sheet_film(isoink::render_sheet(s, report, options));
    });
}

isoink::Scene scene_of(const py::handle& scene, const py::dict& volumes) {
    return isoink::parse_caller_scene(scene_text(scene), provided_of(volumes));
}

py::array_t<float> rgba_of(const isoink::Film& f) {
    const py::ssize_t h = f.height(), w = f.width();
    py::array_t<float> rgba({h, w, py::ssize_t(4)});
    std::memcpy(rgba.mutable_data(), f.rgba_data().data(), sizeof(float) * 4 * std::size_t(h * w));
    return rgba;
}

py::object render(const py::handle& scene, const py::dict& volumes, bool depth, bool ids,
                  int threads) {
    const isoink::Film f = film_of(scene_of(scene, volumes), threads);
    const py::ssize_t h = f.height(), w = f.width();
    py::array_t<float> rgba = rgba_of(f);
    if (!depth && !ids) return std::move(rgba);
    py::dict out;
    out["rgba"] = rgba;
    auto channel = [&](const std::vector<float>& c) {
        py::array_t<float> a({h, w});
        std::memcpy(a.mutable_data(), c.data(), sizeof(float) * std::size_t(h * w));
        return a;
    };
    if (depth) out["depth"] = channel(f.depth_data());
    if (ids) out["id"] = channel(f.id_data());
    return std::move(out);
}

py::dict lines(const py::handle& scene, const py::dict& volumes, int threads) {
    const isoink::Scene s = scene_of(scene, volumes);
    if (!s.sheet.views.empty())
        throw isoink::InputError(
            "scene: sheet: a sheet has a view per panel; isoink.lines takes the lines of one "
            "(drop \"sheet\" and give camera.view)");
    const isoink::RenderProducts p = products_of(s, threads, true);
    std::size_t n = 0;
    for (const isoink::Polyline& l : p.lines)
        n += l.points.size() < 2 ? 0 : l.points.size() - 1 + (l.closed ? 1 : 0);
    py::array_t<double> segments({py::ssize_t(n), py::ssize_t(2), py::ssize_t(3)});
    py::array_t<bool> visible({py::ssize_t(n)});
    py::array_t<int> surface({py::ssize_t(n)}), polyline({py::ssize_t(n)});
    py::list types;
    auto sg = segments.mutable_unchecked<3>();
    auto vi = visible.mutable_unchecked<1>();
    auto su = surface.mutable_unchecked<1>();
    auto pl = polyline.mutable_unchecked<1>();
    py::ssize_t k = 0;
    for (std::size_t li = 0; li < p.lines.size(); ++li) {
        const isoink::Polyline& l = p.lines[li];
        const std::size_t m = l.points.size();
        if (m < 2) continue;
        for (std::size_t i = 0; i + 1 < m + (l.closed ? 1 : 0); ++i, ++k) {
            const std::size_t j = (i + 1) % m;
            for (int c = 0; c < 3; ++c) {
                sg(k, 0, c) = l.points[i][c];
                sg(k, 1, c) = l.points[j][c];
            }
            // A segment is visible where both its ends are.
            vi(k) = l.visible[i] && l.visible[j];
            su(k) = l.surface;
            pl(k) = int(li);
            types.append(isoink::line_type_name(l.type));
        }
    }
    py::dict out;
    out["segments"] = segments;
    out["visible"] = visible;
    out["type"] = py::module_::import("numpy").attr("array")(types, "U");
    out["surface"] = surface;
    out["polyline"] = polyline;
    return out;
}

// `isoink dvh` from Python: a plan folder (a path) or a scene (a dict or its text, with the
// caller's volumes); the JSON's dict, each ROI with its curve as numpy arrays.
py::dict dvh(const py::handle& target, const py::dict& volumes,
             const std::vector<std::string>& rois, const std::string& dose, double prescription_gy,
             int threads) {
    isoink::Scene scene;
    if (py::isinstance<py::str>(target) &&
        std::filesystem::is_directory(target.cast<std::string>())) {
        isoink::FigureOptions o;
        o.folder = target.cast<std::string>();
        o.dose = dose;
        o.prescription_gy = prescription_gy;
        scene = isoink::parse_scene(isoink::dvh_scene(o, rois).doc, "dvh " + o.folder, "");
    } else {
        if (!dose.empty() || prescription_gy > 0.0)
            throw isoink::InputError(
                "dvh: dose and prescription_gy are for a plan folder; a scene names its dose");
        isoink::json doc = isoink::parse_scene_text(scene_text(target), "scene");
        isoink::strip_for_dvh(doc, rois, 0.0);
        scene = isoink::parse_caller_scene(doc.dump(), provided_of(volumes));
    }
    isoink::json warnings = isoink::json::array();
    const std::vector<isoink::PlanDvh> plans =
        interruptible(threads, [&](const isoink::CancelToken&) {
            isoink::Report report;
            report.set_echo(false);
            for (const std::string& w : scene.warnings) report.warn(w);
            const isoink::LoadedVolumes loaded = isoink::load_volumes(scene, report);
            std::vector<isoink::PlanDvh> p = isoink::scene_dvhs(scene, loaded, rois, report);
            warnings = report.to_json().value("warnings", isoink::json::array());
            return p;
        });
    py::object loads = py::module_::import("json").attr("loads");
    py::dict out = loads(isoink::dvh_json(plans).dump());
    out["warnings"] = loads(warnings.dump());  // ROIs without contours, partly outside the dose
    // The curves: each plan's doses and each ROI's volumes, as arrays.
    py::list plan_list = out["plans"];
    for (std::size_t k = 0; k < plans.size(); ++k) {
        py::list roi_list = py::dict(plan_list[k])["rois"];
        for (std::size_t i = 0; i < plans[k].rois.size(); ++i) {
            py::dict r = roi_list[i];
            r["dose_gy"] = py::array_t<double>(py::ssize_t(plans[k].curve_gy.size()),
                                               plans[k].curve_gy.data());
            r["volume_pct"] = py::array_t<double>(py::ssize_t(plans[k].rois[i].curve_pct.size()),
                                                  plans[k].rois[i].curve_pct.data());
        }
    }
    out["rois"] = py::dict(plan_list[0])["rois"];
    return out;
}

// The standard figure of a plan's export folder, as `isoink figure` renders it.
py::array_t<float> figure(const isoink::FigureOptions& o, int threads) {
    const isoink::FigureScene f = isoink::figure_scene(o);
    return rgba_of(film_of(isoink::parse_scene(f.doc, "figure " + o.folder, ""), threads));
}

// An isoink EXR (RGBA, Z, id) as an (H, W, 6) float32 array.
py::array_t<float> read_image(const std::string& path) {
    const isoink::Film f = isoink::read_exr(path);
    const py::ssize_t h = f.height(), w = f.width();
    py::array_t<float> out({h, w, py::ssize_t(6)});
    auto o = out.mutable_unchecked<3>();
    for (py::ssize_t y = 0; y < h; ++y)
        for (py::ssize_t x = 0; x < w; ++x) {
            const auto& c = f.rgba(int(x), int(y));
            for (int k = 0; k < 4; ++k) o(y, x, k) = c[k];
            o(y, x, 4) = f.depth(int(x), int(y));
            o(y, x, 5) = f.surface_id(int(x), int(y));
        }
    return out;
}

PyVolume load(const std::string& path) {
    const json doc = {{"volumes", {{"v", isoink::volume_entry_for_path(path, "isoink.load")}}},
                      {"surfaces", {{{"volume", "v"}, {"isovalue", 0}}}}};
    const isoink::Scene s = isoink::parse_scene(doc, path, "");
    std::map<std::string, isoink::Volume> loaded;
    {
        py::gil_scoped_release release;
        loaded = isoink::load_scene_volumes(s);
    }
    return {std::make_shared<isoink::Volume>(std::move(loaded.at("v")))};
}

}  // namespace

PYBIND11_MODULE(isoink, m) {
    m.doc() =
        "isoink: illustrations of volume data (strokes, spots, contours, silhouettes and "
        "suggestive contours) rendered on the CPU";
    m.attr("__version__") = ISOINK_VERSION;
    isoink::limit_simd_from_environment();  // ISOINK_SIMD, as for the command line
    py::register_exception<isoink::InputError>(m, "InputError", PyExc_ValueError);
    py::register_exception<isoink::UsageError>(m, "UsageError", PyExc_ValueError);

    py::class_<PyVolume>(m, "Volume",
                         "Samples on a grid. From a 3-D numpy array: C order is array[z, y, x], "
                         "Fortran order array[x, y, z]; both are shared without a copy. Other "
                         "layouts are copied into C order.")
        .def(py::init(&make_volume), py::arg("array"), py::arg("spacing") = py::make_tuple(1, 1, 1),
             py::arg("origin") = py::make_tuple(0, 0, 0))
        .def_property_readonly(
            "array",
            [](py::object self) { return volume_array(self.cast<const PyVolume&>(), self); },
            "The samples as a numpy array [z, y, x], shared (no copy)")
        .def_property_readonly("dims",
                               [](const PyVolume& v) {
                                   const auto d = v.volume->dims();
                                   return py::make_tuple(d.x, d.y, d.z);
                               })
        .def_property_readonly("spacing",
                               [](const PyVolume& v) {
                                   const auto s = v.volume->grid().spacing;
                                   return py::make_tuple(s.x, s.y, s.z);
                               })
        .def_property_readonly("origin",
                               [](const PyVolume& v) {
                                   const auto o = v.volume->grid().origin;
                                   return py::make_tuple(o.x, o.y, o.z);
                               })
        .def_property_readonly("dtype",
                               [](const PyVolume& v) {
                                   return std::string(isoink::sample_type_name(v.volume->type()));
                               })
        .def("__repr__", [](const PyVolume& v) {
            const auto d = v.volume->dims();
            return "<isoink.Volume " + std::to_string(d.x) + "×" + std::to_string(d.y) + "×" +
                   std::to_string(d.z) + " " + isoink::sample_type_name(v.volume->type()) + ">";
        });

    m.def("load", &load, py::arg("path"),
          "A volume file (.nrrd .nhdr .nii .nii.gz .mha .mhd), a DICOM CT folder or an RT Dose "
          "file, as the command line reads it");
    m.def(
        "figure",
        [](const std::string& folder, const std::string& view, const std::string& plane,
           const std::vector<double>& levels, double stroke_level, double prescription_gy,
           const std::string& dose, const std::vector<std::string>& views, std::optional<int> width,
           std::optional<int> height, int samples, int threads) {
            isoink::FigureOptions o;
            o.folder = folder;
            o.view = view;
            o.views = views;
            o.plane = plane;
            o.levels = levels;
            o.stroke_level = stroke_level;
            o.prescription_gy = prescription_gy;
            o.dose = dose;
            // A sheet's page is larger than one view's unless its size is given.
            o.width = width.value_or(views.empty() ? 1200 : 1800);
            o.height = height.value_or(views.empty() ? 900 : 1350);
            o.samples = samples;
            return figure(o, threads);
        },
        py::arg("folder"), py::kw_only(), py::arg("view") = "oblique", py::arg("plane") = "auto",
        py::arg("levels") = std::vector<double>{}, py::arg("stroke_level") = 100.0,
        py::arg("prescription_gy") = 0.0, py::arg("dose") = "",
        py::arg("views") = std::vector<std::string>{}, py::arg("width") = py::none(),
        py::arg("height") = py::none(), py::arg("samples") = 4, py::arg("threads") = 0,
        "The standard figure of a plan from its export folder (as `isoink figure`), as an "
        "(H, W, 4) float32 array: the stroked isodose over the targets, the other levels' "
        "outlines, structures, the CT plane, legend and scale; with views, a sheet of them on "
        "one page (default 1200×900, a sheet's 1800×1350)");
    m.def("dvh", &dvh, py::arg("target"), py::arg("volumes") = py::dict(), py::kw_only(),
          py::arg("rois") = std::vector<std::string>{}, py::arg("dose") = "",
          py::arg("prescription_gy") = 0.0, py::arg("threads") = 0,
          "Dose–volume histograms and plan statistics (as `isoink dvh --json`) of a plan folder "
          "or a scene: a dict with prescription_gy, rois (each with its statistics and its "
          "cumulative curve as numpy arrays dose_gy and volume_pct) and plans");
    m.def("read_image", &read_image, py::arg("path"),
          "An EXR isoink wrote, as (H, W, 6) float32: R, G, B, A (linear, premultiplied), depth "
          "and surface id");
    m.def("render", &render, py::arg("scene"), py::arg("volumes") = py::dict(), py::kw_only(),
          py::arg("depth") = false, py::arg("ids") = false, py::arg("threads") = 0,
          "Renders a scene (a dict shaped as the JSON scene, or its text) to an (H, W, 4) float32 "
          "array, linear and premultiplied; with depth or ids, a dict of rgba, depth and id. "
          "`volumes` maps names to isoink.Volume and stands for the scene's entries of those "
          "names.");
    m.def("lines", &lines, py::arg("scene"), py::arg("volumes") = py::dict(), py::kw_only(),
          py::arg("threads") = 0,
          "The scene's lines as arrays: segments (M, 2, 3) world mm, visible (M,), type (M,), "
          "surface (M,), polyline (M,)");
}
