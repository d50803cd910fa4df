# A program outside erythro's tree that uses the installed package (test Package.FindPackage).
cmake_minimum_required(VERSION 3.25)
project(erythro_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(erythro 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE erythro::studies)
