asbuilt_test(asbuilt_algorithms_tests
  SOURCES robust_weights_test.cpp
  LIBS asbuilt_algorithms)
