# Generates version.cpp at build time (not only at configure time) so that the git revision in
# every manifest is the one that was built. The file is rewritten only when its content changes,
# so an unchanged revision recompiles nothing.
set(METROLOC_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/metroloc_version.cpp)
add_custom_target(metroloc_version_gen
  BYPRODUCTS ${METROLOC_VERSION_CPP}
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUT=${METROLOC_VERSION_CPP}
          -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake
  COMMENT "" VERBATIM)
