# A C++17 controller's use of the planner through its C ABI:
#   bash capi/install.sh "$PREFIX"
#   cmake -S examples/cpp -B build -DCMAKE_PREFIX_PATH="$PREFIX" && cmake --build build
#   ./build/replan_loop examples/plans/paper_stairs.yaml
cmake_minimum_required(VERSION 3.16)
project(dcm_planner_example CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(dcm_planner 0.1 REQUIRED)
add_executable(replan_loop replan_loop.cpp)
target_compile_options(replan_loop PRIVATE -Wall -Wextra -Werror)
target_link_libraries(replan_loop PRIVATE dcm_planner::dcm_planner)
