find_package(GTest REQUIRED)
include(GoogleTest)

# Tests reach the shared real data by a path relative to the repository root; where it is absent
# they skip with a message.
set(GILNAV_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data")

file(GLOB GILNAV_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(gilnav_tests ${GILNAV_TEST_SOURCES})
target_link_libraries(gilnav_tests PRIVATE gilnav GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_options(gilnav_tests PRIVATE ${GILNAV_WARNINGS})
# The factor-graph tests check fgo's own Ceres cost functions (private headers in src/fgo).
target_link_libraries(gilnav_tests PRIVATE Ceres::ceres)
# PCL only for the outside-reader check of the simulator's PCD files (pcl_reads_pcd_test.cpp); its headers
# stay out of the library.
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
target_include_directories(gilnav_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(gilnav_tests PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})
target_compile_definitions(gilnav_tests PRIVATE
  GILNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GILNAV_SHARED_DATA="${GILNAV_SHARED_DATA}"
  GILNAV_CLI="$<TARGET_FILE:gilnav_cli>")
add_dependencies(gilnav_tests gilnav_cli)
gtest_discover_tests(gilnav_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# publish() of the outputs allocates nothing once warm: a binary of its own, because it replaces the
# global operator new with a counting one.
add_executable(gilnav_output_alloc_tests alloc/solution_outputs_alloc.cpp)
target_link_libraries(gilnav_output_alloc_tests PRIVATE gilnav GTest::gtest GTest::gtest_main)
target_compile_options(gilnav_output_alloc_tests PRIVATE ${GILNAV_WARNINGS})
target_compile_definitions(gilnav_output_alloc_tests PRIVATE GILNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GILNAV_SHARED_DATA="${GILNAV_SHARED_DATA}")
add_dependencies(gilnav_output_alloc_tests gilnav_cli)
gtest_discover_tests(gilnav_output_alloc_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# The allocation counter replaces the global operator new: its own executable.
add_executable(gilnav_alloc_tests alloc/rt_allocation_test.cpp)
set_target_properties(gilnav_alloc_tests PROPERTIES ENABLE_EXPORTS ON)  # readable stacks for GILNAV_ALLOC_TRAP
target_link_libraries(gilnav_alloc_tests PRIVATE gilnav GTest::gtest GTest::gtest_main)
target_compile_options(gilnav_alloc_tests PRIVATE ${GILNAV_WARNINGS})
target_compile_definitions(gilnav_alloc_tests PRIVATE GILNAV_CLI="$<TARGET_FILE:gilnav_cli>" GILNAV_SHARED_DATA="${GILNAV_SHARED_DATA}" GILNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(gilnav_alloc_tests gilnav_cli)
gtest_discover_tests(gilnav_alloc_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
