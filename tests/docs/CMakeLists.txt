# Every document the tree cites is in the tree (docs/design.md#doc-links). Needs the git
# checkout (the list of tracked files); a source tree without .git skips it.
find_package(Python3 COMPONENTS Interpreter)
find_package(Git)
if(Python3_Interpreter_FOUND AND GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME docs_links
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_links
                   ${PROJECT_SOURCE_DIR})
  # The checker itself: scratch repositories with one known defect each must be reported.
  add_test(NAME docs_links_self_test
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_links --self-test)
  set_tests_properties(docs_links docs_links_self_test PROPERTIES LABELS docs TIMEOUT 60)
else()
  message(STATUS "docs_links test skipped: needs python3, git and a git checkout")
endif()
