# SPDX-License-Identifier: MIT
# Accuracy metrics against the double reference, for the bench, the accuracy tool and the
# accuracy tests (not installed).
add_library(vertexpipe_metrics STATIC metrics.cpp)
target_include_directories(vertexpipe_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vertexpipe_metrics PUBLIC vertexpipe::vertexpipe vertexpipe_reference
                      PRIVATE vertexpipe_warnings)
