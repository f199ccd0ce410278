flapfsi_add_test(test_kinematics SOURCES test_kinematics.cpp LIBS flapfsi::kinematics flapfsi_test_main)
flapfsi_add_test(test_morphology SOURCES test_morphology.cpp LIBS flapfsi::kinematics flapfsi_test_main)
flapfsi_add_test(test_surface_mesh SOURCES test_surface_mesh.cpp LIBS flapfsi::kinematics flapfsi_test_main)
