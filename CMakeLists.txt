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

add_library(isoink_core STATIC
    src/core/camera.cpp
    src/core/error.cpp
    src/core/memory.cpp
    src/core/utf8.cpp
    src/volume/volume.cpp
    src/volume/sample_type.cpp
    src/volume/nan_policy.cpp
    src/volume/nrrd_io.cpp
    src/volume/nifti_reader.cpp
    src/volume/metaimage_reader.cpp
    src/volume/raw_reader.cpp
    src/volume/load_volume.cpp
    src/volume/phantoms.cpp
    src/volume/volume_stats.cpp
    src/volume/macrocells.cpp
    src/volume/kernels.cpp
    src/volume/gaussian_crop.cpp
    src/volume/dicom_file.cpp
    src/volume/dicom_dose.cpp
    src/volume/dicom_structure.cpp
    src/volume/dicom_catalog.cpp
    src/surface/trilinear_roots.cpp
    src/surface/crossings.cpp
    src/surface/skip_map.cpp
    src/surface/curvature.cpp
    src/surface/analytic_shapes.cpp
    src/surface/cube_cases.cpp
    src/surface/marching_cubes.cpp
    src/strokes/carry_centres.cpp
    src/strokes/centres.cpp
    src/strokes/slabs.cpp
    src/strokes/slab_bvh.cpp
    src/strokes/embree_device.cpp
    src/strokes/contour_planes.cpp
    src/strokes/spots.cpp
    src/strokes/hatch.cpp
    src/strokes/texture_table.cpp
    src/lines/brute_force.cpp
    src/lines/cell_lines.cpp
    src/lines/chain.cpp
    src/lines/seeded_search.cpp
    src/lines/visibility.cpp
    src/lines/line_families.cpp
    src/lines/style.cpp
    src/lines/line_field.cpp
    src/lines/hysteresis.cpp
    src/lines/surface_scale.cpp
    src/render/film.cpp
    src/render/shading.cpp
    src/render/render.cpp
    src/core/atomic_file.cpp
    src/metrics/image_error.cpp
    src/metrics/curvature_error.cpp
    src/metrics/line_agreement.cpp
    src/metrics/line_drawing_metrics.cpp
    src/io/image_writer.cpp
    src/io/image_reader.cpp
    src/io/report.cpp
    src/io/montage.cpp
    src/io/image_module.cpp
    src/io/line_drawing.cpp
    src/io/annotations.cpp
    src/io/plot.cpp
    src/io/png_writer.cpp
    src/io/srgb8.cpp
)
target_include_directories(isoink_core PUBLIC src ${TEEM_INCLUDE_DIR} ${NIFTI_INCLUDE_DIR})
target_link_libraries(isoink_core PUBLIC glm::glm TBB::tbb ${CMAKE_DL_LIBS}
    nlohmann_json::nlohmann_json embree DCMTK::dcmdata DCMTK::oflog DCMTK::ofstd PkgConfig::CAIRO PkgConfig::DEFLATE PNG::PNG ${TEEM_LIBRARY} ${NIFTIIO_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB)
target_compile_options(isoink_core PRIVATE -Wall -Wextra)

# Image I/O through OpenImageIO, in a module loaded on first use (src/io/image_module.h): its
# ~260 shared libraries no longer load with every process. Sanitizer builds link the same code
# into the program instead: LeakSanitizer's exit-time tracer crashes ("Tracer caught signal 11")
# in a process that has dlopen'ed OpenImageIO's libraries (seen with GCC 12's libsanitizer).
if(ISOINK_SANITIZE)
    add_library(isoink_image_io STATIC src/io/image_module_oiio.cpp)
    target_link_libraries(isoink_image_io PUBLIC OpenImageIO::OpenImageIO)
    target_link_libraries(isoink_core PUBLIC isoink_image_io)
    target_compile_definitions(isoink_core PRIVATE ISOINK_IMAGE_MODULE_LINKED)
else()
    add_library(isoink_image_io MODULE src/io/image_module_oiio.cpp)
    target_link_libraries(isoink_image_io PRIVATE OpenImageIO::OpenImageIO)
    set_target_properties(isoink_image_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
    add_dependencies(isoink_core isoink_image_io)
    target_compile_definitions(isoink_core PRIVATE
        ISOINK_IMAGE_MODULE_BUILT="$<TARGET_FILE:isoink_image_io>")
endif()
target_include_directories(isoink_image_io PRIVATE src)
target_compile_options(isoink_image_io PRIVATE -Wall -Wextra -fvisibility=hidden)

add_library(isoink_app STATIC
    src/app/json_reader.cpp
    src/app/scene.cpp
    src/app/scene_figure.cpp
    src/app/scene_overrides.cpp
    src/app/scene_volumes.cpp
    src/app/frame_plan.cpp
    src/app/figure_annotations.cpp
    src/app/build_textures.cpp
    src/app/line_stages.cpp
    src/app/render_pipeline.cpp
    src/app/shared_work.cpp
    src/app/command_render.cpp
    src/app/command_info.cpp
    src/app/command_phantom.cpp
    src/app/command_probe.cpp
    src/app/command_compare.cpp
    src/app/command_study.cpp
    src/app/figure_scene.cpp
    src/app/command_figure.cpp
    src/app/batch_jobs.cpp
    src/app/command_batch.cpp
)
target_link_libraries(isoink_app PUBLIC isoink_core CLI11::CLI11)
target_compile_options(isoink_app PRIVATE -Wall -Wextra)
target_compile_definitions(isoink_app PRIVATE ISOINK_VERSION="${PROJECT_VERSION}")

add_executable(isoink src/app/main.cpp)
target_link_libraries(isoink PRIVATE isoink_app)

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
    set_target_properties(isoink_core isoink_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
    pybind11_add_module(isoink_python src/python/isoink_module.cpp)
    set_target_properties(isoink_python PROPERTIES OUTPUT_NAME isoink
        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
    target_link_libraries(isoink_python PRIVATE isoink_app)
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
