find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(isoink_tests
    test_util.cpp
    dicom_writer.cpp
    plan_folder.cpp
    shapes/analytic_contours.cpp
    contours_field_test.cpp
    contours_staircase_test.cpp
    structure_command_test.cpp
    figure_layers_test.cpp
    figure_command_test.cpp
    figure_sheet_test.cpp
    dvh_command_test.cpp
    gauge_command_test.cpp
    core_camera_test.cpp
    volume_readers_test.cpp
    volume_phantoms_test.cpp
    volume_voxel_view_test.cpp
    surface_roots_test.cpp
    surface_crossings_test.cpp
    surface_skip_test.cpp
    render_test.cpp
    render_coincident_faces_test.cpp
    render_shading_test.cpp
    io_image_test.cpp
    surface_curvature_test.cpp
    surface_marching_cubes_test.cpp
    strokes_carry_test.cpp
    strokes_test.cpp
    strokes_stiff_test.cpp
    strokes_hatch_test.cpp
    docs_tables_test.cpp
    metrics_test.cpp
    metrics_dose_volume_test.cpp
    metrics_gauge_test.cpp
    reference_images_test.cpp
    dicom_rt_test.cpp
    lines_contours_test.cpp
    lines_search_test.cpp
    cancel_test.cpp
    lines_style_test.cpp
    lines_family_table_test.cpp
    lines_drawing_test.cpp
    volume_stats_test.cpp
    stability/stability_test.cpp
    app_scene_test.cpp
    app_frame_plan_test.cpp
    app_cli_test.cpp
    app_batch_test.cpp
    atomic_output_test.cpp
    fuzz_inputs_test.cpp
    real_data_test.cpp
    texture_pixel_sizes_test.cpp
)
# The tests read images with OpenImageIO themselves (the program only through its module).
target_link_libraries(isoink_tests PRIVATE isoink_cli OpenImageIO::OpenImageIO GTest::gtest GTest::gtest_main)
target_include_directories(isoink_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(ISOINK_SANITIZE)
    target_compile_definitions(isoink_tests PRIVATE ISOINK_IMAGE_MODULE_LINKED)
endif()
target_compile_definitions(isoink_tests PRIVATE
    ISOINK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ISOINK_BUILD_DIR="${PROJECT_BINARY_DIR}"
    ISOINK_BINARY="$<TARGET_FILE:isoink>"
    ISOINK_VERSION="${PROJECT_VERSION}")
add_dependencies(isoink_tests isoink)
gtest_discover_tests(isoink_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT 600)

# Shards of a batch under real GNU parallel (scripts/setup.sh installs it): their union is the
# one-process run, bit for bit.
add_test(NAME BatchEngines.GnuParallelShardsEqualOneProcess
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/batch_parallel_check.sh $<TARGET_FILE:isoink> 2)
# The Python module under pytest (Debian's python3-pytest), when it is built.
if(ISOINK_PYTHON)
    add_test(NAME Python.Module
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.Module PROPERTIES ENVIRONMENT
        "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ISOINK_BINARY=$<TARGET_FILE:isoink>;ISOINK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
# `isoink view` in headless Chromium through Selenium (scripts/setup.sh --browser); bounded.
add_test(NAME Browser.Viewer
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_view.py)
set_tests_properties(Browser.Viewer PROPERTIES TIMEOUT 400 ENVIRONMENT
    "ISOINK_BINARY=$<TARGET_FILE:isoink>;ISOINK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# The gauge study's page driven by scripted observers (scripts/gauge_observer.py).
add_test(NAME Browser.Gauge
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_gauge.py)
set_tests_properties(Browser.Gauge PROPERTIES TIMEOUT 400 ENVIRONMENT
    "ISOINK_BINARY=$<TARGET_FILE:isoink>;ISOINK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# `isoink view`'s server against raw sockets (Python's standard library).
add_test(NAME View.ServerSockets
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/view)
set_tests_properties(View.ServerSockets PROPERTIES TIMEOUT 300 ENVIRONMENT
    "ISOINK_BINARY=$<TARGET_FILE:isoink>;ISOINK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# Includes run down the rooms only; every header says what it holds; no room is over a fifth.
add_test(NAME Architecture.IncludesRunDownward
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_rooms.py ${PROJECT_SOURCE_DIR}/src)
# The tree is clang-formatted; a failure names the files (scripts/format.sh rewrites them).
add_test(NAME Format.TreeIsClangFormatted COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
