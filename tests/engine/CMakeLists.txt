asbuilt_test(asbuilt_engine_tests
  SOURCES progress_test.cpp
  LIBS asbuilt_engine nlohmann_json::nlohmann_json)
