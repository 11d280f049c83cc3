# SPDX-License-Identifier: MIT
# The reference pipeline's own tests need only the reference library; the sphere-map helpers
# live in the core library.
vertexpipe_add_test(test_reference
  SOURCES test_stages.cpp test_pipeline.cpp
  LIBS vertexpipe::reference
  LABELS reference)
vertexpipe_add_test(test_spheremap
  SOURCES test_spheremap.cpp
  LIBS vertexpipe::vertexpipe vertexpipe::reference
  LABELS reference)
