# gads::core — the algorithms. Links Eigen, PCL and OpenCV only (never LCM or
# MuJoCo; tests/lint checks the includes).
add_library(gads_core
  src/check.cc
  src/camera.cc
  src/camera_preset.cc
  src/depth_image.cc
  src/depth_filter.cc
  src/colormap.cc
  src/pose.cc
  src/depth_io.cc
  src/direction.cc
  src/surfaces.cc
  src/containers.cc
  src/centre_of_mass.cc
  src/scene.cc
  src/seeds.cc
  src/hemisphere.cc
  src/reprojection.cc
  src/synthetic_scene.cc
  src/gripper.cc
  src/quality_model.cc
  src/analytic_quality_model.cc
  src/analytic_quality_model_reference.cc
  src/learned_quality_model.cc
  src/thread_pool.cc
  src/cem.cc
  src/grasp_collision.cc
  src/planner.cc
  src/image_codecs.cc
)
add_library(gads::core ALIAS gads_core)
# The file readers (depth_io.cc) parse JSON with nlohmann-json (header-only)
# and ROS camera_info YAML with yaml-cpp, both privately.
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
gads_target_defaults(gads_core)
target_include_directories(gads_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gads_core
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_dnn pcl_common lz4 Threads::Threads ${CMAKE_DL_LIBS}
          nlohmann_json::nlohmann_json yaml-cpp)
# imgcodecs is opened with dlopen() on first use (image_codecs.h says why): only
# its headers and soname are needed here.
target_include_directories(gads_core SYSTEM PRIVATE
  $<TARGET_PROPERTY:opencv_imgcodecs,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(gads_core PRIVATE
  GADS_IMGCODECS_SONAME="$<TARGET_SONAME_FILE_NAME:opencv_imgcodecs>")
# The shipped learned quality model (models/, docs/learned-model.md): looked
# up installed first, then in the source tree (ResolveModelFile).
target_compile_definitions(gads_core PRIVATE
  GADS_MODEL_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gads/models"
  GADS_MODEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}/models")
# PCL 1.13 exports no imported targets for its components: use its variables,
# scoped to this target.
target_include_directories(gads_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(gads_core PRIVATE ${PCL_DEFINITIONS})
set_target_properties(gads_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# gads::yaml — YAML files onto the core config structs (yaml-cpp). A separate
# target so that gads::core's public interface stays Eigen/OpenCV only.
add_library(gads_yaml yaml/src/config_yaml.cc)
add_library(gads::yaml ALIAS gads_yaml)
gads_target_defaults(gads_yaml)
target_include_directories(gads_yaml PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/yaml/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gads_yaml PUBLIC gads::core yaml-cpp)

# gads::json — the JSON form of vectors, rotations and poses (one convention:
# position + quaternion_wxyz with w >= 0) and of floats (shortest form) for
# the plan JSON of `gads` and the simulator's reports. Separate, like
# gads::yaml, for the same reason.
add_library(gads_json json/src/pose_json.cc json/src/float_json.cc)
add_library(gads::json ALIAS gads_json)
gads_target_defaults(gads_json)
target_include_directories(gads_json PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/json/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gads_json PUBLIC gads::core nlohmann_json::nlohmann_json)

# Exported as gads::core, gads::yaml, gads::json (cmake/GadsInstall.cmake).
gads_install_library(gads_core)
gads_install_library(gads_yaml)
gads_install_library(gads_json)
install(DIRECTORY include/gads yaml/include/gads json/include/gads
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
