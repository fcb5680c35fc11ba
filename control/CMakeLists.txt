# Three layers, each its own target (docs/architecture.md, "Layers"):
#   fbsim_model    control/model/    analytic robot models: Eigen only, no files, no Bullet
#   fbsim_parsers  control/parsers/  model files read into the model layer's structs
#   fbsim_control  control/*.cpp     the papers' controllers: link the model, never Bullet
file(GLOB FBSIM_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cpp)
add_library(fbsim_model STATIC ${FBSIM_MODEL_SOURCES})
target_include_directories(fbsim_model PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(fbsim_model PUBLIC Eigen3::Eigen)
fbsim_target_warnings(fbsim_model)

file(GLOB FBSIM_PARSERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/parsers/*.cpp)
add_library(fbsim_parsers STATIC ${FBSIM_PARSERS_SOURCES})
target_link_libraries(fbsim_parsers PUBLIC fbsim_model nlohmann_json::nlohmann_json)
fbsim_target_warnings(fbsim_parsers)

file(GLOB FBSIM_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(fbsim_control STATIC ${FBSIM_CONTROL_SOURCES})
target_link_libraries(fbsim_control PUBLIC fbsim_model)
fbsim_target_warnings(fbsim_control)
