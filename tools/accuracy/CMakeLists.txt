# SPDX-License-Identifier: MIT
# vertexpipe-accuracy: the tables and the error map of docs/accuracy.md.
find_package(CLI11 CONFIG REQUIRED)
find_package(PNG REQUIRED)
add_executable(vertexpipe-accuracy main.cpp measure.cpp trade.cpp spheremap_methods.cpp
                                   png_image.cpp)
target_link_libraries(vertexpipe-accuracy PRIVATE vertexpipe vertexpipe_reference
                      vertexpipe_meshdata vertexpipe_metrics CLI11::CLI11 PNG::PNG
                      vertexpipe_warnings)
