# the web app: API tests and end-to-end tests in headless Chromium

# the API and the static files, over real sockets (httplib::Client against a server on a free port)
imhap_test(server_tests view/server_test.cc)
target_link_libraries(server_tests PRIVATE imhap_view PkgConfig::IMHAP_HTTPLIB nlohmann_json::nlohmann_json)
target_include_directories(server_tests PRIVATE ${HTTPLIB_INCLUDE_DIR})
target_compile_definitions(server_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# the server under slow, idle, hostile and many clients (raw sockets on 127.0.0.1, latency bounds:
# run alone, not beside other tests)
add_executable(server_load_tests view/server_load_test.cc)
target_link_libraries(server_load_tests PRIVATE imhap_view GTest::gtest_main imhap_warnings nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(server_load_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IMHAP_CLI="$<TARGET_FILE:imhap>")
add_dependencies(server_load_tests imhap)
gtest_discover_tests(server_load_tests DISCOVERY_MODE PRE_TEST PROPERTIES RUN_SERIAL TRUE)

# the page's playback controller against the C++ controller's cases (tests/data/playback_cases.json)
# and the page in headless Chromium (playwright-core, Debian's chromium), when node and the
# front-end packages (`npm ci --prefix web`) are there
set(web_modules "${PROJECT_SOURCE_DIR}/web/node_modules")
if(IMHAP_NODE)
  add_test(NAME Web.PlaybackCases
           COMMAND ${IMHAP_NODE} ${PROJECT_SOURCE_DIR}/web/tests/playback_cases.mjs
                   ${PROJECT_SOURCE_DIR}/tests/data/playback_cases.json)
  set_tests_properties(Web.PlaybackCases PROPERTIES SKIP_RETURN_CODE 77)
  # the page's reading of the library's range messages (the body-aware sliders)
  add_test(NAME Web.RangeMessages COMMAND ${IMHAP_NODE} ${PROJECT_SOURCE_DIR}/web/tests/ranges_cases.mjs)
  # the page's curves against `imhap render`'s angle definitions, on clips imhap generates
  add_test(NAME Web.CurvesAsRender
           COMMAND ${IMHAP_NODE} ${PROJECT_SOURCE_DIR}/web/tests/curves_cases.mjs --imhap $<TARGET_FILE:imhap>
                   --source ${PROJECT_SOURCE_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/web-curves)
  set_tests_properties(Web.RangeMessages PROPERTIES PASS_REGULAR_EXPRESSION "ranges: [0-9]+ passed, 0 failed")
  set_tests_properties(Web.CurvesAsRender PROPERTIES PASS_REGULAR_EXPRESSION "curves: [0-9]+ passed, 0 failed")
endif()
find_program(IMHAP_CHROMIUM NAMES chromium chromium-browser PATHS /usr/bin NO_DEFAULT_PATH)
# the browser test also times the page against issue 12's budgets (first picture 1.5 s, a
# parameter change 150 ms, the office plan 300 ms) and prints the figures; speed targets belong to
# benchmarks, so the test fails only past IMHAP_WEB_BUDGET_SCALE times them (a slow or shared CI
# machine must not turn a timing into a red build); a sanitizer build's server is slower still
set(IMHAP_WEB_BUDGET_SCALE 3 CACHE STRING "Web.EndToEnd fails past this many times the page's time budgets")
if(IMHAP_SANITIZE)
  math(EXPR web_budget_scale "${IMHAP_WEB_BUDGET_SCALE} * 3")
else()
  set(web_budget_scale ${IMHAP_WEB_BUDGET_SCALE})
endif()
if(IMHAP_NODE AND IMHAP_CHROMIUM AND EXISTS "${web_modules}/playwright-core" AND EXISTS "${web_modules}/three")
  add_test(NAME Web.EndToEnd
           COMMAND ${IMHAP_NODE} ${PROJECT_SOURCE_DIR}/web/tests/e2e.mjs
                   --server $<TARGET_FILE:imhap> --server-arg serve --server-arg --port --server-arg 0
                   --server-arg --web-dir --server-arg ${PROJECT_SOURCE_DIR}/web --web-dir ${PROJECT_SOURCE_DIR}/web
                   --chromium ${IMHAP_CHROMIUM} --artifacts ${CMAKE_CURRENT_BINARY_DIR}/web-e2e
                   --budget-scale ${web_budget_scale})
  set_tests_properties(Web.EndToEnd PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "e2e: [0-9]+ passed, 0 failed")
endif()
