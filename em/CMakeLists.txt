add_library(tagforge_em
  types.cpp
  po.cpp
  rcs_map.cpp
  embree_scene.cpp
  sbr.cpp
  po_solver.cpp
  sweep.cpp
  vaa_line.cpp
  vaa_linear.cpp
  compare.cpp
  vaa_model.cpp
  rcs_solver.cpp)
add_library(tagforge::em ALIAS tagforge_em)
target_link_libraries(tagforge_em PUBLIC tagforge::geometry tagforge::core Eigen3::Eigen
  PRIVATE tagforge::warnings embree OpenMP::OpenMP_CXX)
