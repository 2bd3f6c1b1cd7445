# the command line's hardening (issue 12): budgets, all-or-nothing writes, signals, symlinks,
# strict numbers, notes, adapting defaults; and the README's "Use" block run line by line
imhap_test(cli_hardening_tests cli/hardening_test.cc)
target_compile_definitions(cli_hardening_tests PRIVATE IMHAP_CLI="$<TARGET_FILE:imhap>"
                                                       IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_hardening_tests imhap)
imhap_test(cli_library_tests cli/budget_test.cc)

add_test(NAME Cli.ReadmeUseBlock
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_use.sh $<TARGET_FILE:imhap> ${PROJECT_SOURCE_DIR})
set_tests_properties(Cli.ReadmeUseBlock PROPERTIES TIMEOUT 300)
