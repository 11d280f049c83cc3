# SPDX-License-Identifier: MIT
# Programs that show how an engine uses vertexpipe. Each checks its own results and is run as a
# test (label `example`), so the project's test command builds and runs it; they use the public
# headers only, as an installed vertexpipe would provide them.
find_package(Threads REQUIRED)

add_executable(vertexpipe_example_instanced_skinning instanced_skinning.cpp)
target_link_libraries(vertexpipe_example_instanced_skinning PRIVATE vertexpipe::vertexpipe
                      Threads::Threads vertexpipe_warnings)
add_test(NAME example_instanced_skinning COMMAND vertexpipe_example_instanced_skinning)
set_tests_properties(example_instanced_skinning PROPERTIES LABELS example)
