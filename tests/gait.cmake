# the natural walk against normative gait data (tests/data/WinterTableA1.txt)
imhap_test(gait_tests motion/gait_norms_test.cc motion/gait_quality_test.cc)
target_compile_definitions(gait_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
