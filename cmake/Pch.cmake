# Precompiled headers, per target (SWARMFUSE_PCH, default ON).
#
# Most of our compile time is spent parsing third-party headers, not our code
# (apps/cmd_run.cc: 13.8 of its 15.6 s; estimator/swarm_estimator.cc: 4.6 of
# 10.6 s). Each target with at least three sources precompiles the
# third-party headers that its own sources include, once, instead of once per
# file. Only headers a source already includes are used, so a target never
# gets a header (or needs an include path) that it did not have; each PCH is
# built with its target's own flags, so it also works in the sanitizer and
# fuzzer builds.
option(SWARMFUSE_PCH "Precompile the third-party headers of each target" ON)

set(_swarmfuse_pch_candidates
  "<Eigen/Core>" "<Eigen/Dense>" "<Eigen/Geometry>" "<Eigen/Sparse>" "<Eigen/Cholesky>"
  "<Eigen/Eigenvalues>" "<Eigen/SparseCholesky>" "<ceres/ceres.h>" "<ceres/rotation.h>"
  "<ceres/autodiff_cost_function.h>" "<ceres/manifold.h>" "<CLI/CLI.hpp>" "<fmt/format.h>"
  "<fmt/ostream.h>" "<fmt/ranges.h>" "<fmt/os.h>" "<yaml-cpp/yaml.h>" "<nlohmann/json.hpp>"
  "<gtest/gtest.h>" "<gmock/gmock.h>" "<benchmark/benchmark.h>"
  "<boost/math/distributions/chi_squared.hpp>" "<opencv2/core.hpp>" "<opencv2/imgproc.hpp>"
  "<opencv2/dnn.hpp>")
set(_swarmfuse_pch_std <algorithm> <cmath> <functional> <map> <memory> <optional> <set>
  <string> <vector>)

function(swarmfuse_precompile target)
  get_target_property(type ${target} TYPE)
  if(NOT type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
    return()
  endif()
  get_target_property(srcs ${target} SOURCES)
  get_target_property(dir ${target} SOURCE_DIR)
  set(count 0)
  set(found)
  foreach(s IN LISTS srcs)
    if(NOT s MATCHES "\\.cc$")
      continue()
    endif()
    math(EXPR count "${count} + 1")
    if(NOT IS_ABSOLUTE "${s}")
      set(s "${dir}/${s}")
    endif()
    file(STRINGS "${s}" includes REGEX "^#include <")
    foreach(h IN LISTS _swarmfuse_pch_candidates)
      string(FIND "${includes}" "#include ${h}" at)
      if(at GREATER -1)
        list(APPEND found "${h}")
      endif()
    endforeach()
  endforeach()
  if(count LESS 3 OR NOT found)
    return()
  endif()
  list(REMOVE_DUPLICATES found)
  # C++ only: a target may also compile C (transport/ gets the generated IDL
  # code). $<ANGLE-R> is the ">" that would end the generator expression.
  set(headers)
  foreach(h IN LISTS _swarmfuse_pch_std found)
    string(REGEX REPLACE ">$" "$<ANGLE-R>" h "${h}")
    list(APPEND headers "$<$<COMPILE_LANGUAGE:CXX>:${h}>")
  endforeach()
  target_precompile_headers(${target} PRIVATE ${headers})
endfunction()

# Every target defined under `dir` and its subdirectories.
function(_swarmfuse_targets dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    _swarmfuse_targets("${sub}" more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

if(SWARMFUSE_PCH)
  _swarmfuse_targets("${PROJECT_SOURCE_DIR}" _swarmfuse_all_targets)
  foreach(t IN LISTS _swarmfuse_all_targets)
    swarmfuse_precompile(${t})
  endforeach()
endif()
