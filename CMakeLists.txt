cmake_minimum_required(VERSION 3.20)
project(isoink VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()

option(ISOINK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ISOINK_BUILD_BENCH "Build the benchmarks" ON)
option(ISOINK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ISOINK_FUZZ "Build the libFuzzer targets (clang; ASan + UBSan); see fuzz/README.md" OFF)
if(ISOINK_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "ISOINK_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
    endif()
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()
if(ISOINK_SANITIZE)
    add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -fno-sanitize-recover=undefined,float-cast-overflow)
    add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(hwy REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(Imath REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(DCMTK REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# Debian's OpenImageIO config names /usr/include/opencv4 even when OpenCV is absent.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_inc)
    list(FILTER _oiio_inc EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
endif()

# Teem's exported target points at Debian's build machine; find the library directly.
find_library(TEEM_LIBRARY NAMES teem REQUIRED)
find_path(TEEM_INCLUDE_DIR teem/nrrd.h REQUIRED)
# Debian's NIfTI CMake config names files that do not exist; find the libraries directly.
find_library(NIFTIIO_LIBRARY NAMES niftiio REQUIRED)
find_library(ZNZ_LIBRARY NAMES znz REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti1_io.h PATH_SUFFIXES nifti REQUIRED)

# One static library per room (src/<room>/), each linking only the rooms below it, in the order
# of DESIGN.md's map and README's "Where things are": core · volume · dicom, surface · strokes,
# lines · render · metrics, io · scene · pipeline · figure, batch · cli (and the Python module).
# An include that runs up a room fails to link (the lower library is resolved before the upper
# one), and the test Architecture.IncludesRunDownward names any such include.
add_library(isoink_core STATIC
    src/core/atomic_file.cpp
    src/core/camera.cpp
    src/core/camera_lanes.cpp
    src/core/error.cpp
    src/core/memory.cpp
    src/core/simd.cpp
    src/core/utf8.cpp
)
target_include_directories(isoink_core PUBLIC src ${TEEM_INCLUDE_DIR} ${NIFTI_INCLUDE_DIR})
target_link_libraries(isoink_core PUBLIC glm::glm TBB::tbb hwy::hwy)
target_compile_options(isoink_core PRIVATE -Wall -Wextra)

add_library(isoink_volume STATIC
    src/volume/finite_scan.cpp
    src/volume/gaussian_crop.cpp
    src/volume/kernels.cpp
    src/volume/load_volume.cpp
    src/volume/macrocells.cpp
    src/volume/metaimage_reader.cpp
    src/volume/nan_policy.cpp
    src/volume/nifti_reader.cpp
    src/volume/nifti_writer.cpp
    src/volume/nrrd_io.cpp
    src/volume/phantoms.cpp
    src/volume/raw_reader.cpp
    src/volume/sample_type.cpp
    src/volume/volume.cpp
    src/volume/volume_stats.cpp
)
target_link_libraries(isoink_volume PUBLIC isoink_core ${TEEM_LIBRARY} ${NIFTIIO_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB PkgConfig::DEFLATE)
target_compile_options(isoink_volume PRIVATE -Wall -Wextra)

add_library(isoink_contours STATIC
    src/contours/contour_field.cpp
    src/contours/pixel_staircase.cpp
    src/contours/plane_distance.cpp
    src/contours/planar_contours.cpp
)
target_link_libraries(isoink_contours PUBLIC isoink_core TBB::tbb)
target_compile_options(isoink_contours PRIVATE -Wall -Wextra)

add_library(isoink_dicom STATIC
    src/dicom/dicom_catalog.cpp
    src/dicom/dicom_dose.cpp
    src/dicom/dicom_file.cpp
    src/dicom/dicom_structure.cpp
)
target_link_libraries(isoink_dicom PUBLIC isoink_volume isoink_contours DCMTK::dcmdata DCMTK::oflog DCMTK::ofstd)
target_compile_options(isoink_dicom PRIVATE -Wall -Wextra)

add_library(isoink_surface STATIC
    src/surface/analytic_shapes.cpp
    src/surface/crossings.cpp
    src/surface/cube_cases.cpp
    src/surface/curvature.cpp
    src/surface/marching_cubes.cpp
    src/surface/packet_roots.cpp
    src/surface/packet_walk.cpp
    src/surface/skip_map.cpp
    src/surface/trilinear_roots.cpp
)
target_link_libraries(isoink_surface PUBLIC isoink_volume)
# Each SIMD lane repeats the one-ray walk's and roots' operations to the bit: no fused multiply-adds.
set_source_files_properties(src/surface/packet_roots.cpp src/surface/packet_walk.cpp
                            src/surface/trilinear_roots.cpp src/surface/crossings.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_options(isoink_surface PRIVATE -Wall -Wextra)

add_library(isoink_strokes STATIC
    src/strokes/carry_centres.cpp
    src/strokes/centres.cpp
    src/strokes/contour_planes.cpp
    src/strokes/embree_device.cpp
    src/strokes/hatch.cpp
    src/strokes/slab_bvh.cpp
    src/strokes/slabs.cpp
    src/strokes/spots.cpp
    src/strokes/texture_table.cpp
)
target_link_libraries(isoink_strokes PUBLIC isoink_surface embree)
target_compile_options(isoink_strokes PRIVATE -Wall -Wextra)

add_library(isoink_lines STATIC
    src/lines/brute_force.cpp
    src/lines/cell_lines.cpp
    src/lines/chain.cpp
    src/lines/hysteresis.cpp
    src/lines/line_families.cpp
    src/lines/line_field.cpp
    src/lines/seeded_search.cpp
    src/lines/style.cpp
    src/lines/surface_scale.cpp
    src/lines/visibility.cpp
)
target_link_libraries(isoink_lines PUBLIC isoink_surface)
target_compile_options(isoink_lines PRIVATE -Wall -Wextra)

add_library(isoink_render STATIC
    src/render/composite.cpp
    src/render/film.cpp
    src/render/render.cpp
    src/render/shade_queue.cpp
    src/render/shading.cpp
)
# The lanes of the shade queue and of the camera repeat shade()'s and ray()'s operations to the
# bit: no fused multiply-adds.
set_source_files_properties(src/render/shade_queue.cpp src/render/shading.cpp
                            src/core/camera.cpp src/core/camera_lanes.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(isoink_render PUBLIC isoink_strokes)
target_compile_options(isoink_render PRIVATE -Wall -Wextra)

add_library(isoink_metrics STATIC
    src/metrics/curvature_error.cpp
    src/metrics/dose_volume.cpp
    src/metrics/gauge_stats.cpp
    src/metrics/image_error.cpp
    src/metrics/line_agreement.cpp
    src/metrics/line_drawing_metrics.cpp
)
target_link_libraries(isoink_metrics PUBLIC isoink_lines isoink_render)
target_compile_options(isoink_metrics PRIVATE -Wall -Wextra)

add_library(isoink_io STATIC
    src/io/annotations.cpp
    src/io/cairo_file.cpp
    src/io/dvh_plot.cpp
    src/io/gauge_plots.cpp
    src/io/image_module.cpp
    src/io/image_reader.cpp
    src/io/image_writer.cpp
    src/io/jpeg_writer.cpp
    src/io/line_drawing.cpp
    src/io/montage.cpp
    src/io/plot.cpp
    src/io/png_writer.cpp
    src/io/report.cpp
    src/io/srgb8.cpp
)
target_link_libraries(isoink_io PUBLIC isoink_lines isoink_render nlohmann_json::nlohmann_json PkgConfig::CAIRO PNG::PNG JPEG::JPEG ZLIB::ZLIB ${CMAKE_DL_LIBS})
target_compile_options(isoink_io PRIVATE -Wall -Wextra)

# Image I/O through OpenImageIO, in a module loaded on first use (src/io/image_module.h): its
# ~260 shared libraries no longer load with every process. Sanitizer builds link the same code
# into the program instead: LeakSanitizer's exit-time tracer crashes ("Tracer caught signal 11")
# in a process that has dlopen'ed OpenImageIO's libraries (seen with GCC 12's libsanitizer).
if(ISOINK_SANITIZE)
    add_library(isoink_image_io STATIC src/io/image_module_oiio.cpp)
    target_link_libraries(isoink_image_io PUBLIC OpenImageIO::OpenImageIO)
    target_link_libraries(isoink_io PUBLIC isoink_image_io)
    target_compile_definitions(isoink_io PRIVATE ISOINK_IMAGE_MODULE_LINKED)
else()
    add_library(isoink_image_io MODULE src/io/image_module_oiio.cpp)
    target_link_libraries(isoink_image_io PRIVATE OpenImageIO::OpenImageIO)
    set_target_properties(isoink_image_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
    add_dependencies(isoink_io isoink_image_io)
    target_compile_definitions(isoink_io PRIVATE
        ISOINK_IMAGE_MODULE_BUILT="$<TARGET_FILE:isoink_image_io>")
endif()
target_include_directories(isoink_image_io PRIVATE src)
target_compile_options(isoink_image_io PRIVATE -Wall -Wextra -fvisibility=hidden)

add_library(isoink_scene STATIC
    src/scene/json_reader.cpp
    src/scene/scene.cpp
    src/scene/scene_figure.cpp
    src/scene/scene_overrides.cpp
)
target_link_libraries(isoink_scene PUBLIC isoink_io isoink_metrics isoink_dicom)
target_compile_options(isoink_scene PRIVATE -Wall -Wextra)

add_library(isoink_pipeline STATIC
    src/pipeline/build_textures.cpp
    src/pipeline/figure_annotations.cpp
    src/pipeline/figure_framing.cpp
    src/pipeline/frame_plan.cpp
    src/pipeline/line_stages.cpp
    src/pipeline/plan_dvh.cpp
    src/pipeline/render_pipeline.cpp
    src/pipeline/scene_volumes.cpp
    src/pipeline/shared_work.cpp
    src/pipeline/view_sheet.cpp
)
target_link_libraries(isoink_pipeline PUBLIC isoink_scene)
target_compile_options(isoink_pipeline PRIVATE -Wall -Wextra)

add_library(isoink_figure STATIC
    src/figure/figure_scene.cpp
)
target_link_libraries(isoink_figure PUBLIC isoink_scene)
target_compile_options(isoink_figure PRIVATE -Wall -Wextra)

add_library(isoink_batch STATIC
    src/batch/batch_jobs.cpp
)
target_link_libraries(isoink_batch PUBLIC isoink_scene)
target_compile_options(isoink_batch PRIVATE -Wall -Wextra)
target_compile_definitions(isoink_batch PRIVATE ISOINK_VERSION="${PROJECT_VERSION}")

# Pages built into the program (cmake/embed_files.cmake): OUTPUT defines FUNCTION of HEADER.
function(isoink_embed_files output header function comment)
    string(REPLACE ";" "|" list "${ARGN}")
    add_custom_command(
        OUTPUT ${output}
        COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} -DFILES=${list} -DHEADER=${header}
                -DFUNCTION=${function} -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
        DEPENDS ${ARGN} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
        COMMENT "${comment}"
        VERBATIM)
endfunction()

# The viewer (`isoink view`): its session, its server, and its page built into the program.
set(_page ${CMAKE_SOURCE_DIR}/src/view/page)
isoink_embed_files(${CMAKE_BINARY_DIR}/generated/page_files.cpp view/page_files.h embedded_files
    "Building the viewer's page into the program"
    ${_page}/index.html ${_page}/view.js ${_page}/view.css)
add_library(isoink_view STATIC
    src/view/view_session.cpp
    src/view/view_server.cpp
    ${CMAKE_BINARY_DIR}/generated/page_files.cpp
)
target_include_directories(isoink_view PUBLIC src)
target_link_libraries(isoink_view PUBLIC isoink_pipeline PkgConfig::HTTPLIB)
target_compile_options(isoink_view PRIVATE -Wall -Wextra)

# The gauge study (`isoink gauge`): probes, the kit, its scoring, and the task page built in.
set(_page ${CMAKE_SOURCE_DIR}/src/gauge/page)
isoink_embed_files(${CMAKE_BINARY_DIR}/generated/gauge_page_files.cpp gauge/gauge_page_files.h
    gauge_page_files "Building the gauge study's page into the program"
    ${_page}/gauge.html ${_page}/gauge.js ${_page}/gauge.css)
add_library(isoink_gauge STATIC
    src/gauge/gauge_probes.cpp
    src/gauge/gauge_kit.cpp
    src/gauge/gauge_score.cpp
    ${CMAKE_BINARY_DIR}/generated/gauge_page_files.cpp
)
target_include_directories(isoink_gauge PUBLIC src)
target_link_libraries(isoink_gauge PUBLIC isoink_pipeline)
target_compile_options(isoink_gauge PRIVATE -Wall -Wextra)

add_library(isoink_cli STATIC
    src/cli/command_batch.cpp
    src/cli/command_compare.cpp
    src/cli/command_dvh.cpp
    src/cli/command_figure.cpp
    src/cli/command_gauge.cpp
    src/cli/command_info.cpp
    src/cli/command_phantom.cpp
    src/cli/command_structure.cpp
    src/cli/command_probe.cpp
    src/cli/command_render.cpp
    src/cli/command_study.cpp
    src/cli/command_view.cpp
    src/cli/common_flags.cpp
)
target_link_libraries(isoink_cli PUBLIC isoink_pipeline isoink_figure isoink_batch isoink_view isoink_gauge
    CLI11::CLI11)
target_compile_options(isoink_cli PRIVATE -Wall -Wextra)
target_compile_definitions(isoink_cli PRIVATE ISOINK_VERSION="${PROJECT_VERSION}")

add_executable(isoink src/cli/main.cpp)
target_link_libraries(isoink PRIVATE isoink_cli)
target_compile_definitions(isoink PRIVATE ISOINK_VERSION="${PROJECT_VERSION}")

# The Python module (pybind11 from Debian's pybind11-dev, for Debian's /usr/bin/python3, whose
# python3-numpy it is used with): build/python/isoink*.so. Not in sanitizer or fuzz builds (an
# ASan extension needs the runtime preloaded into python).
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
set(_isoink_python_default OFF)
if(pybind11_FOUND AND NOT ISOINK_SANITIZE AND NOT ISOINK_FUZZ)
    set(_isoink_python_default ON)
endif()
option(ISOINK_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ${_isoink_python_default})
if(ISOINK_PYTHON)
    find_package(pybind11 2.10 CONFIG REQUIRED)
    set_target_properties(isoink_core isoink_volume isoink_contours isoink_dicom isoink_surface isoink_strokes
        isoink_lines isoink_render isoink_metrics isoink_io isoink_scene isoink_pipeline
        isoink_figure isoink_batch isoink_gauge isoink_cli PROPERTIES POSITION_INDEPENDENT_CODE ON)
    pybind11_add_module(isoink_python src/python/isoink_module.cpp)
    set_target_properties(isoink_python PROPERTIES OUTPUT_NAME isoink
        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
    target_link_libraries(isoink_python PRIVATE isoink_pipeline isoink_figure)
    target_compile_options(isoink_python PRIVATE -Wall -Wextra)
    target_compile_definitions(isoink_python PRIVATE ISOINK_VERSION="${PROJECT_VERSION}")
endif()

if(ISOINK_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(ISOINK_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(ISOINK_FUZZ)
    add_subdirectory(fuzz)
endif()
