add_library(tgboa_dynamics STATIC rotor_mixer.cpp quadrotor_model.cpp)
target_link_libraries(tgboa_dynamics PUBLIC tgboa_core Eigen3::Eigen)
