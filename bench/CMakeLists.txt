find_package(benchmark REQUIRED)

# Whole renders side by side (prints a Markdown table); run by bench/run.sh.
add_executable(isoink_bench_raycast bench_raycast.cpp)
target_link_libraries(isoink_bench_raycast PRIVATE isoink_io isoink_metrics isoink_dicom)

# Micro-benchmarks of the hot loops (Google Benchmark).
add_executable(isoink_bench_micro bench_micro.cpp)
target_link_libraries(isoink_bench_micro PRIVATE isoink_io isoink_metrics isoink_dicom benchmark::benchmark)

# Curvature accuracy and speed against closed form (prints a Markdown table).
add_executable(isoink_bench_curvature bench_curvature.cpp)
target_link_libraries(isoink_bench_curvature PRIVATE isoink_io isoink_metrics isoink_dicom)

# The stroke pipeline stage by stage, and marching cubes alone for the VTK comparison.
add_executable(isoink_bench_strokes bench_strokes.cpp)
target_link_libraries(isoink_bench_strokes PRIVATE isoink_io isoink_metrics isoink_dicom)

# Burns et al.'s Figure 7: seeded line search against brute force, 64³ … 512³ (prints Markdown).
add_executable(isoink_bench_lines bench_lines.cpp)
target_link_libraries(isoink_bench_lines PRIVATE isoink_io isoink_metrics isoink_dicom)

# Structure-set rasterisation: 20 pelvis ROIs at 1 mm, 1 thread against all, exactness in the band.
add_executable(isoink_bench_structures bench_structures.cpp)
target_link_libraries(isoink_bench_structures PRIVATE isoink_io isoink_metrics isoink_dicom)

# Loading stage by stage (read, macrocells, statistics) per file; bench/load_vs_numpy.py runs it.
add_executable(isoink_bench_load bench_load.cpp)
target_link_libraries(isoink_bench_load PRIVATE isoink_io isoink_metrics isoink_dicom)

# A DICOM plan with known dose–volume histograms, for bench/dvh_vs_peers.py (written with the
# tests' DICOM writer).
add_executable(isoink_bench_dvh_phantom dvh_phantom.cpp ${PROJECT_SOURCE_DIR}/tests/dicom_writer.cpp)
target_include_directories(isoink_bench_dvh_phantom PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(isoink_bench_dvh_phantom PRIVATE isoink_io isoink_metrics isoink_dicom)
