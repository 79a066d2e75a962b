# sim module: the swarm simulator (library target swarmfuse_sim).
add_library(swarmfuse_sim
  comm_model.cc
  detection_model.cc
  faults.cc
  flight.cc
  formation.cc
  scenario.cc
  scenario_yaml.cc
  simulator.cc
  trajectory.cc
  uwb_model.cc
  vio_model.cc
)
target_include_directories(swarmfuse_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmfuse_sim PUBLIC swarmfuse_core Eigen3::Eigen PRIVATE swarmfuse_io yaml-cpp fmt::fmt)

# The round-trip test also links io; the library itself does not.
swarmfuse_test(sim_test
  SOURCES
    comm_model_test.cc
    detection_model_test.cc
    faults_test.cc
    flight_test.cc
    formation_test.cc
    scenario_test.cc
    simulator_test.cc
    trajectory_test.cc
    uwb_model_test.cc
    vio_model_test.cc
  LIBS swarmfuse_sim swarmfuse_io)
