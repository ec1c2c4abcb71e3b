# libpursuit_agents: pure agent cores (learning, cooperation, escapee strategies), ChaserNode, EscapeeNode.
file(GLOB PURSUIT_AGENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(pursuit_agents STATIC ${PURSUIT_AGENTS_SOURCES})
target_include_directories(pursuit_agents PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_agents PUBLIC pursuit_bus Eigen3::Eigen PRIVATE spdlog::spdlog)
pursuit_strict(pursuit_agents)
