# SPDX-License-Identifier: MIT
# A consumer of an installed vertexpipe: find_package() and one target, no special flags.
cmake_minimum_required(VERSION 3.16)
project(vertexpipe_consumer_find_package LANGUAGES CXX)
find_package(vertexpipe 0.1 CONFIG REQUIRED)
add_executable(vertexpipe_consumer ../consumer.cpp)
target_link_libraries(vertexpipe_consumer PRIVATE vertexpipe::vertexpipe vertexpipe::reference)
