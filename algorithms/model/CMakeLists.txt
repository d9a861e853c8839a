# asbuilt_model: the feature model's operations above its records (storage/model_store.hpp) —
# edits as pure functions, JSON of features and models. Plain C++ (no OCCT); construction from
# data and the solids (OpenCASCADE, algorithms/model/solids/) add their files and targets here.
add_library(asbuilt_model STATIC
  feature_edit.cpp
  feature_json.cpp
)
target_link_libraries(asbuilt_model PUBLIC asbuilt_storage nlohmann_json::nlohmann_json
                      PRIVATE asbuilt_warnings)
