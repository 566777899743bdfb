# Dependencies come from Debian packages; the guards let a parent project provide its own
# targets (add_subdirectory / FetchContent) without a second find.
include(GNUInstallDirs)

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
endif()
if(NOT TARGET glm::glm)
  find_package(glm REQUIRED)
endif()
