# Builds the ihs/disk pair-style plugin against the headers of the LAMMPS Python wheel.
# The wheel's own find_package(LAMMPS) config is broken, so the header folder is passed in.
cmake_minimum_required(VERSION 3.16)
project(ihsdisk_plugin CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(LAMMPS_PY_DIR "" CACHE PATH "site-packages/lammps of the LAMMPS wheel")
set(VENV_DIR "" CACHE PATH "virtualenv that holds mpi.h (mpich wheel)")
if(NOT EXISTS "${LAMMPS_PY_DIR}/include/lammps/pair.h")
  message(FATAL_ERROR "LAMMPS_PY_DIR='${LAMMPS_PY_DIR}' has no include/lammps/pair.h: point it at site-packages/lammps")
endif()
if(NOT EXISTS "${VENV_DIR}/include/mpi.h")
  message(FATAL_ERROR "VENV_DIR='${VENV_DIR}' has no include/mpi.h (it comes with the mpich wheel)")
endif()
add_library(ihsdiskplugin MODULE ihs_disk_plugin.cpp pair_ihs_disk.cpp fix_nve_disk.cpp
            fix_ihs_rescale.cpp)
target_include_directories(ihsdiskplugin PRIVATE "${LAMMPS_PY_DIR}/include/lammps" "${VENV_DIR}/include" "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(ihsdiskplugin PRIVATE LAMMPS_SMALLBIG)
target_compile_options(ihsdiskplugin PRIVATE -O3 -Wall -Wextra)
# __FILE__ (LAMMPS' FLERR in error messages) would embed the clone's absolute path: map it to the
# project-relative one, so two clones build the same bytes (and run.json's plugin_sha256 agrees)
target_compile_options(ihsdiskplugin PRIVATE
                       "-ffile-prefix-map=${CMAKE_CURRENT_SOURCE_DIR}=plugins"
                       "-ffile-prefix-map=${CMAKE_BINARY_DIR}=build/plugin")
# Symbols of liblammps and libmpi resolve from the host process at load time.
# Built into staging/: scripts/bootstrap.sh installs it next to this build folder only after it
# passed its check (scripts/plugin_check.py), so a failed build never replaces the good plugin.
set_target_properties(ihsdiskplugin PROPERTIES PREFIX "" SUFFIX ".so"
                      LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/staging")
