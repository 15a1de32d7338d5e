cmake_minimum_required(VERSION 3.25)
project(raymarch VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RAYMARCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RAYMARCH_STATIC_RUNTIME "Link libstdc++ and libgcc statically (portable binaries for the GPU machine)" OFF)

find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(glfw3 3.3 REQUIRED)
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)

# Warnings as errors on our own code only.
set(RAYMARCH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Werror)

if(RAYMARCH_STATIC_RUNTIME)
  add_link_options(-static-libstdc++ -static-libgcc)
endif()

include(cmake/EmbedShaders.cmake)
raymarch_embed_shaders(raymarch_shaders ${CMAKE_CURRENT_SOURCE_DIR}/shaders)

file(GLOB RAYMARCH_CORE_SOURCES CONFIGURE_DEPENDS
  src/scene/*.cpp src/sdf/*.cpp src/gpu/*.cpp src/render/*.cpp src/util/*.cpp src/viewer/*.cpp)
add_library(raymarch_core STATIC ${RAYMARCH_CORE_SOURCES})
target_include_directories(raymarch_core PUBLIC src)
target_include_directories(raymarch_core SYSTEM PUBLIC ${STB_INCLUDE_DIR})
target_compile_options(raymarch_core PRIVATE ${RAYMARCH_WARNINGS})
target_link_libraries(raymarch_core PUBLIC raymarch_shaders PkgConfig::EPOXY PkgConfig::EGL PkgConfig::IMGUI glfw glm::glm Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(raymarch_core PUBLIC GLM_FORCE_CXX17)

file(GLOB RAYMARCH_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
add_executable(raymarch ${RAYMARCH_APP_SOURCES})
target_compile_options(raymarch PRIVATE ${RAYMARCH_WARNINGS})
target_link_libraries(raymarch PRIVATE raymarch_core CLI11::CLI11)


if(RAYMARCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
