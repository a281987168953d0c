add_library(tagforge_geometry
  mesh.cpp
  prism.cpp
  plate.cpp
  dihedral.cpp
  trihedral.cpp
  icosphere.cpp
  cr_array_tag.cpp
  vaa_tag.cpp
  vaa_board.cpp
  vaa_linear_tag.cpp
  fab_gerber.cpp
  fab_layout.cpp
  spec.cpp
  mesh_io.cpp)
add_library(tagforge::geometry ALIAS tagforge_geometry)
target_link_libraries(tagforge_geometry PUBLIC tagforge::core Eigen3::Eigen
  PRIVATE tagforge::warnings assimp::assimp)

# CGAL is heavy to compile: it stays in this one translation unit, in its own library.
add_library(tagforge_solid solid.cpp solid_process.cpp)
add_library(tagforge::solid ALIAS tagforge_solid)
target_link_libraries(tagforge_solid PUBLIC tagforge::geometry PRIVATE CGAL::CGAL)
target_compile_options(tagforge_solid PRIVATE -Wall -Wextra)
