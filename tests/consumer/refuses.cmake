# Configures the consumer project asking for version REQUEST of the package installed in PREFIX
# (version VERSION): the configure must fail, saying the installed version is not compatible.
file(REMOVE_RECURSE ${BUILD})
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE} -B ${BUILD} -DREQUEST=${REQUEST}
                        -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_CXX_COMPILER=${CXX}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "compatible with requested version \"${REQUEST}\"" said)
string(FIND "${err}" "version: ${VERSION}" named)
if(rc EQUAL 0 OR said EQUAL -1 OR named EQUAL -1)
  message(FATAL_ERROR "find_package(lookaround ${REQUEST}) against ${VERSION} was not refused "
                      "(${rc}):\n${out}\n${err}")
endif()
