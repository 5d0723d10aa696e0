# imdial_grasp: the object grasping module (OG) and its offline replay on recorded clouds.
# PCL is used only inside src/ (og.cc holds the heavy PCL templates). pcd.cc writes LZF with
# liblzf, not PCL's copy of it: linking pcl_io for that one function pulled ~50 shared libraries
# into every imdial command's start-up (about 0.1 s).
#
# PCL is found by its libraries and headers, not find_package(PCL): Debian's PCLConfig pulls in
# VTK, whose exported targets need MPI::MPI_C and fail to configure here; we need none of that.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(assimp REQUIRED)
find_path(IMDIAL_PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.14 REQUIRED)
set(_pcl_libs)
find_package(liblzf REQUIRED)
# og.cc instantiates SACSegmentation itself, except in the sanitizer build (see there).
set(_pcl_components common sample_consensus)
if(IMDIAL_SANITIZE)
  list(APPEND _pcl_components search kdtree segmentation filters)
endif()
foreach(c ${_pcl_components})
  find_library(IMDIAL_PCL_${c} pcl_${c} REQUIRED)
  list(APPEND _pcl_libs ${IMDIAL_PCL_${c}})
endforeach()

imdial_library(grasp
  src/pcd.cc
  src/depth.cc
  src/og.cc
  src/og_rule.cc
  src/pose.cc
  src/synth.cc
  src/mesh_io.cc
  src/fill.cc
  src/replay.cc
)
target_link_libraries(imdial_grasp PUBLIC imdial_formats Eigen3::Eigen PRIVATE ${_pcl_libs} opencv_core opencv_imgproc assimp::assimp cholmod liblzf::liblzf)
target_include_directories(imdial_grasp SYSTEM PRIVATE ${IMDIAL_PCL_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS})
set_source_files_properties(src/og.cc PROPERTIES COMPILE_DEFINITIONS
  "IMDIAL_PCL_SEGMENTATION_LIBRARY=$<BOOL:${IMDIAL_SANITIZE}>")
