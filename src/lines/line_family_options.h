// What a scene asks of the line families, one group of fields per family, and the two
// interfaces through which a family's table row (lines/line_families.h) fills and uses them:
// LineKeyReader, which the scene implements over its `lines` object (lines/ sees no scene
// types), and LineFamilyContext, what the pipeline knows of a surface and a view when the row
// makes the family's line functions.
#pragma once

#include "core/math.h"

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace isoink {

class Camera;

struct LineFamilyOptions {
    // contour
    bool contours = true;
    // Contours kept where the smoothed field's normal is within this of perpendicular to the view
    // (|n̂_σ·v| ≤ confirm): silhouettes the surface still has at the scale. 1: every contour.
    double contour_confirm = 0.5;
    // suggestive
    bool suggestive = false;
    // DeCarlo's ε relative to the surface's scale: D_w s > threshold × κ² (lines/surface_scale.h).
    double suggestive_threshold = 0.1;
    // The earlier absolute form, when given: D_w s > ε / (volume diagonal)².
    std::optional<double> suggestive_epsilon;
    // plane: cutting planes, each a unit normal and an offset (mm)
    std::vector<std::pair<vec3, double>> planes;
    // terminator: the unit direction toward a light
    std::optional<vec3> terminator;
};

// A JSON object of the scene as a family reads it. Every call that finds a value of the wrong
// type or out of range throws the scene's InputError, naming the file and the key's path.
class LineKeyReader {
public:
    virtual ~LineKeyReader() = default;
    virtual bool has(const std::string& key) const = 0;
    virtual bool boolean(const std::string& key, bool fallback) = 0;
    virtual double number(const std::string& key, double fallback, double lo, double hi) = 0;
    virtual double number_required(const std::string& key) = 0;
    virtual std::string string_required(const std::string& key) = 0;
    virtual vec3 vector3(const std::string& key) = 0;  // exactly three numbers
    // An array of objects: its length, and a reader for element i (checked to be an object).
    virtual std::size_t array_size(const std::string& key) = 0;
    virtual std::unique_ptr<LineKeyReader> element(const std::string& key, std::size_t i) = 0;
    virtual void finish() const = 0;  // throws naming the first key never read
    [[noreturn]] virtual void fail(const std::string& key, const std::string& expected) const = 0;
};

// What a family's line functions are made from, for one surface and one view.
struct LineFamilyContext {
    const Camera* camera = nullptr;
    bool interior = false;     // the style asks for interior contours: contours evaluate s
    double curvedness = 0.0;   // the surface's scale κ (lines/surface_scale.h)
    double diagonal_mm = 1.0;  // the diagonal of the surface's volume's world box
};

}  // namespace isoink
