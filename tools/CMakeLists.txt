find_package(Eigen3 REQUIRED NO_MODULE)
# OpenCVConfig.cmake ships only in Debian's umbrella libopencv-dev (which
# pulls every module, VTK included); scripts/deps.sh installs just the four
# module packages we use, so find those directly when the config is absent.
find_package(OpenCV QUIET COMPONENTS core calib3d imgproc imgcodecs)
if(NOT OpenCV_FOUND)
  find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  set(OpenCV_LIBS)
  foreach(m core calib3d imgproc imgcodecs)
    find_library(OpenCV_${m}_LIBRARY opencv_${m} REQUIRED)
    add_library(opencv_${m}_imported UNKNOWN IMPORTED)
    set_target_properties(opencv_${m}_imported PROPERTIES IMPORTED_LOCATION ${OpenCV_${m}_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${OpenCV_INCLUDE_DIR})
    list(APPEND OpenCV_LIBS opencv_${m}_imported)
  endforeach()
  message(STATUS "OpenCV: module libraries found directly (${OpenCV_INCLUDE_DIR})")
endif()
find_package(Boost REQUIRED COMPONENTS serialization)
find_package(CGAL REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()

# The config reader, alone (the config fuzzer links it without the generator).
add_library(excov_gen_config STATIC gen/config.cpp)
target_include_directories(excov_gen_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(excov_gen_config PUBLIC yaml-cpp)

# The generator's pieces. CGAL is confined to occlusion, face_footprint and
# swath: its headers are slow to compile.
set(EXCOV_GEN_SOURCES
  gen/camera_model.cpp
  gen/yaw_set.cpp
  gen/view_frustum.cpp
  gen/occlusion.cpp
  gen/face_footprint.cpp
  gen/motion_primitives.cpp
  gen/swath.cpp
  gen/provenance.cpp
  gen/table_builder.cpp)
add_library(excov_gen_lib STATIC ${EXCOV_GEN_SOURCES})
target_include_directories(excov_gen_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(excov_gen_lib PUBLIC excov_gen_config excov::format Eigen3::Eigen ${OpenCV_LIBS} yaml-cpp
  Boost::serialization PRIVATE CGAL::CGAL)
find_package(Threads REQUIRED)
target_link_libraries(excov_gen_lib PUBLIC Threads::Threads)

# The same generator under ASan + UBSan, for tests/ (test_generator_asan).
if(EXCOV_TESTS AND EXCOV_SANITIZE_TOOLS)
  add_library(excov_gen_lib_asan STATIC ${EXCOV_GEN_SOURCES} gen/config.cpp)
  target_include_directories(excov_gen_lib_asan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gen)
  target_link_libraries(excov_gen_lib_asan PUBLIC excov::format Eigen3::Eigen ${OpenCV_LIBS} yaml-cpp
    Boost::serialization Threads::Threads PRIVATE CGAL::CGAL)
  target_compile_options(excov_gen_lib_asan PUBLIC -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(excov_gen_lib_asan PUBLIC -fsanitize=address,undefined)
endif()

add_executable(excov-gen gen/main.cpp)
target_link_libraries(excov-gen PRIVATE excov_gen_lib CLI11::CLI11)

add_executable(excov-dump dump/main.cpp dump/footprint_image.cpp)
target_link_libraries(excov-dump PRIVATE excov_gen_lib CLI11::CLI11)

# Benchmarks (Google Benchmark): figures recorded in docs/benchmarks.md.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_queries bench/bench_queries.cpp)
  target_link_libraries(bench_queries PRIVATE excov_gen_lib excov::planner benchmark::benchmark)
  target_compile_definitions(bench_queries PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# excov-sim: worlds, depth camera, beam-model mapping, the metric and its
# upper bound, the run loop. The tools need OctoMap (they read .bt/.ot
# worlds and benchmark its mapping); only the runtime's adapter is optional.
if(NOT TARGET excov::octomap)
  message(FATAL_ERROR "excov-sim needs liboctomap-dev (scripts/deps.sh installs it; -DEXCOV_TOOLS=OFF builds the runtime and "
                      "planner without it)")
endif()
# The world files and the ground truth's grid, alone (the world fuzzer links them).
set(EXCOV_WORLD_IO_SOURCES sim/world_grid.cpp sim/world_transform.cpp sim/world_loader.cpp sim/mesh_files.cpp sim/mesh_voxelizer.cpp)
add_library(excov_world_io STATIC ${EXCOV_WORLD_IO_SOURCES})
target_include_directories(excov_world_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(excov_world_io PUBLIC excov::runtime excov::octomap PRIVATE CGAL::CGAL)
set(EXCOV_SIM_SOURCES sim/clearance.cpp sim/office_world.cpp sim/two_rooms_world.cpp sim/maze_world.cpp
  sim/procedural_worlds.cpp sim/storeys_world.cpp sim/oracle.cpp sim/world_view.cpp
  sim/depth_camera.cpp sim/beam_integrator.cpp sim/coverage_metric.cpp sim/pilot_run.cpp
  sim/truth_lattice.cpp sim/observable_bound.cpp sim/pilot.cpp sim/solvers.cpp sim/plan_pictures.cpp
  sim/run_files.cpp sim/experiment_table.cpp sim/line_plot.cpp)
# The HTML report (html_report.cpp) copies three.js into each page it writes,
# from npm's tools/report/node_modules (npm ci --prefix tools/report, or
# scripts/deps.sh); without it write_html_report throws saying so.
set(EXCOV_THREE_DIR ${PROJECT_SOURCE_DIR}/tools/report/node_modules/three CACHE PATH "The npm package three (for the HTML report)")
if(NOT EXISTS ${EXCOV_THREE_DIR}/build/three.module.js)
  message(STATUS "excov: three.js not installed in ${EXCOV_THREE_DIR}: the HTML report will fail until `npm ci --prefix tools/report`")
endif()
list(APPEND EXCOV_SIM_SOURCES sim/html_report.cpp)
set_source_files_properties(sim/html_report.cpp PROPERTIES COMPILE_DEFINITIONS "EXCOV_THREE_DIR=\"${EXCOV_THREE_DIR}\"")
# The report's page, style and scripts: files in tools/report/, embedded at build time.
set(EXCOV_REPORT_ASSETS kStyle=report/report.css kErrorCapture=report/error_capture.js kViewer=report/viewer.js
    kViewHtml=report/view.html)
set(EXCOV_REPORT_ASSET_FILES)
set(EXCOV_REPORT_ASSET_ARGS)
foreach(a IN LISTS EXCOV_REPORT_ASSETS)
  string(REGEX REPLACE "^[^=]*=" "" f "${a}")
  string(REGEX REPLACE "=.*$" "" n "${a}")
  list(APPEND EXCOV_REPORT_ASSET_FILES ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND EXCOV_REPORT_ASSET_ARGS "${n}=${CMAKE_CURRENT_SOURCE_DIR}/${f}")
endforeach()
string(REPLACE ";" "|" EXCOV_REPORT_ASSET_ARGS "${EXCOV_REPORT_ASSET_ARGS}")  # one argument
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.hpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.hpp "-DASSETS=${EXCOV_REPORT_ASSET_ARGS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/report/embed.cmake
  DEPENDS ${EXCOV_REPORT_ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/report/embed.cmake
  COMMENT "Embedding the report's page, style and scripts" VERBATIM)
list(APPEND EXCOV_SIM_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.hpp)
# The commit a report names: `git describe` at build time (cmake/source_commit.cmake).
add_custom_target(excov_source_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/excov/source_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/source_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/excov/source_commit.hpp VERBATIM)
add_library(excov_sim_lib STATIC ${EXCOV_SIM_SOURCES})
target_include_directories(excov_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(excov_sim_lib excov_source_commit)
target_link_libraries(excov_sim_lib PUBLIC excov_world_io excov::planner excov_gen_lib ${OpenCV_LIBS} excov::octomap PRIVATE CGAL::CGAL)
# The coverage planner's MIP solver (--solver cbc), when CBC was found (runtime/).
if(TARGET excov::cbc)
  target_link_libraries(excov_sim_lib PRIVATE excov::cbc)
endif()
# The same simulator under ASan + UBSan, on the sanitized generator (test_sim_asan).
if(EXCOV_TESTS AND EXCOV_SANITIZE_TOOLS)
  add_library(excov_sim_lib_asan STATIC ${EXCOV_SIM_SOURCES} ${EXCOV_WORLD_IO_SOURCES})
  target_include_directories(excov_sim_lib_asan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim ${CMAKE_CURRENT_SOURCE_DIR}/common
    PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  add_dependencies(excov_sim_lib_asan excov_source_commit)
  target_link_libraries(excov_sim_lib_asan PUBLIC excov::planner excov_gen_lib_asan ${OpenCV_LIBS} excov::octomap
    PRIVATE CGAL::CGAL)
endif()
add_executable(excov-sim sim/main.cpp)
target_link_libraries(excov-sim PRIVATE excov_sim_lib CLI11::CLI11)
target_compile_definitions(excov-sim PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# bench_orienteering: the orienteering solvers on instance files (docs/benchmarks.md,
# "Orienteering"); no Google Benchmark: one solve is the unit measured.
add_executable(bench_orienteering bench/bench_orienteering.cpp)
target_link_libraries(bench_orienteering PRIVATE excov::planner CLI11::CLI11)
target_include_directories(bench_orienteering PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
if(TARGET excov::cbc)
  target_link_libraries(bench_orienteering PRIVATE excov::cbc)
endif()

# bench_onboard: OnboardExplorer's CPU time per frame on the simulator's
# images (docs/benchmarks.md, "On board").
add_executable(bench_onboard bench/bench_onboard.cpp)
target_link_libraries(bench_onboard PRIVATE excov_sim_lib CLI11::CLI11)
target_include_directories(bench_onboard PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_compile_definitions(bench_onboard PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(benchmark_FOUND)
  add_executable(bench_mapping bench/bench_mapping.cpp)
  target_link_libraries(bench_mapping PRIVATE excov_sim_lib benchmark::benchmark)
  target_compile_definitions(bench_mapping PRIVATE EXCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
