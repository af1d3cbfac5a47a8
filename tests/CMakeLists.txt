add_subdirectory(support)
add_subdirectory(pipeline)
add_subdirectory(stages/profiles)
add_subdirectory(stages/filtering)
add_subdirectory(stages/mapping)
add_subdirectory(stages/export)
add_subdirectory(stages/multimap)
add_subdirectory(stages/localization)
add_subdirectory(stages/import)
add_subdirectory(stages/registration)
add_subdirectory(stages/planning)
add_subdirectory(stages/robot)
add_subdirectory(stages/collision)
add_subdirectory(tools/simulator)
add_subdirectory(tools/render)
add_subdirectory(e2e)

# One .clang-format for every source (STYLE 15), checked with the rest of the tests.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME style.clang_format
    COMMAND bash -c "git ls-files '*.cpp' '*.hpp' | xargs ${CLANG_FORMAT} --dry-run --Werror"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
