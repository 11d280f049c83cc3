# SPDX-License-Identifier: MIT
# A consumer that builds vertexpipe from source inside its own tree (add_subdirectory), as an
# engine vendoring it would. VERTEXPIPE_SOURCE_DIR points at the vertexpipe checkout.
cmake_minimum_required(VERSION 3.25)
project(vertexpipe_consumer_subdirectory LANGUAGES CXX)
if(NOT VERTEXPIPE_SOURCE_DIR)
  message(FATAL_ERROR "set VERTEXPIPE_SOURCE_DIR to the vertexpipe source tree")
endif()
add_subdirectory(${VERTEXPIPE_SOURCE_DIR} vertexpipe EXCLUDE_FROM_ALL)
add_executable(vertexpipe_consumer ../consumer.cpp)
target_link_libraries(vertexpipe_consumer PRIVATE vertexpipe::vertexpipe vertexpipe::reference)
