find_package(benchmark REQUIRED)
file(GLOB GILNAV_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${GILNAV_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gilnav benchmark::benchmark benchmark::benchmark_main)
  target_compile_options(${name} PRIVATE ${GILNAV_WARNINGS})
  target_compile_definitions(${name} PRIVATE GILNAV_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
    GILNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()
# The LiDAR benchmark's baselines (PCL GICP, KdTreeFLANN) use PCL; the library does not.
if(TARGET lidar_bench)
  find_package(PCL 1.10 REQUIRED COMPONENTS common filters kdtree search registration)
  target_include_directories(lidar_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(lidar_bench PRIVATE ${PCL_LIBRARIES})
  # GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads as PCL's GICP (Umeyama) instantiates them.
  target_compile_options(lidar_bench PRIVATE -Wno-array-bounds)
endif()
