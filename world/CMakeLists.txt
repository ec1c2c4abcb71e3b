# libpursuit_world: the pure world core and WorldNode.
file(GLOB PURSUIT_WORLD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(pursuit_world STATIC ${PURSUIT_WORLD_SOURCES})
target_include_directories(pursuit_world PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_world PUBLIC pursuit_bus Eigen3::Eigen PRIVATE spdlog::spdlog)
pursuit_strict(pursuit_world)
