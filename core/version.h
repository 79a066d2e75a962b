// The software version, set once in CMakeLists.txt (project(... VERSION)).
#ifndef SWARMFUSE_CORE_VERSION_H_
#define SWARMFUSE_CORE_VERSION_H_

#ifndef SWARMFUSE_VERSION
#error "SWARMFUSE_VERSION is defined by CMake (core/CMakeLists.txt)"
#endif

namespace swarmfuse {
inline constexpr const char* kVersion = SWARMFUSE_VERSION;
}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_VERSION_H_
