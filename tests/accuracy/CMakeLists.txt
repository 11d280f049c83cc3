# SPDX-License-Identifier: MIT
# Accuracy: the metrics library, the extremes suite and the randomised property tests, each
# run on every ISA this CPU has (docs/accuracy.md).
vertexpipe_add_test(test_accuracy_metrics SOURCES test_metrics.cpp
                    LIBS vertexpipe_metrics LABELS accuracy)
vertexpipe_add_test(test_accuracy_extremes SOURCES test_extremes.cpp
                    LIBS vertexpipe vertexpipe_reference vertexpipe_meshdata LABELS accuracy)
vertexpipe_add_test(test_accuracy_properties SOURCES test_properties.cpp
                    LIBS vertexpipe vertexpipe_reference vertexpipe_meshdata LABELS accuracy)
