# the readers' limits (include/imhap/io/limits.h): hostile inputs refused with clear errors
imhap_test(limits_tests io/limits_test.cc)
