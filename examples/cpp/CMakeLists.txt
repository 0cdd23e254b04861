# A GIRONA500 control loop embedding the aeroqp kernel without Python.
#   cmake --install <aeroqp build> --component cpp --prefix <prefix>
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH="<prefix>;$(python -m cmeel cmake)"
cmake_minimum_required(VERSION 3.18)
project(aeroqp_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(aeroqp 0.1 REQUIRED)

add_executable(girona500_loop girona500_loop.cpp)
target_link_libraries(girona500_loop PRIVATE aeroqp::core)
