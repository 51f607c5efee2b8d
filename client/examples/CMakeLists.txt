# Example clients in other languages: Java (against gads_lcm.jar and
# Debian's lcm.jar) and Lua 5.2 (Debian's liblcm-lua + the generated gads
# Lua package). Built here, run by tests/daemon (docs/protocol.md).
# Python: encode/decode with the generated package (no LCM runtime on
# Debian), run from the install tree by tests/package (package.python).
if(TARGET gads_proto_lcm)
  install(PROGRAMS python/gads_message_example.py DESTINATION ${CMAKE_INSTALL_DATADIR}/gads/examples)
endif()
if(NOT GADS_BUILD_DAEMON)
  return()
endif()

if(GADS_HAVE_JAVA)
  set(classes ${CMAKE_CURRENT_BINARY_DIR}/java_classes)
  set(jar ${CMAKE_CURRENT_BINARY_DIR}/gads_examples.jar)
  add_custom_command(
    OUTPUT ${jar}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${classes}
    COMMAND ${GADS_JAVAC} -nowarn -encoding UTF-8 -cp ${GADS_LCM_JAVA_JAR}:${GADS_LCM_JAR}
            -d ${classes} ${CMAKE_CURRENT_SOURCE_DIR}/java/GadsSendExample.java
    COMMAND ${GADS_JAR} cf ${jar} -C ${classes} .
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/java/GadsSendExample.java ${GADS_LCM_JAVA_JAR}
            gads_proto_lcm_java
    COMMENT "javac: gads_examples.jar (GadsSendExample)"
    VERBATIM)
  add_custom_target(gads_examples_java ALL DEPENDS ${jar})
  set(GADS_EXAMPLES_JAR ${jar} CACHE INTERNAL "the Java example client's jar")
  install(FILES ${jar} DESTINATION ${CMAKE_INSTALL_DATADIR}/gads/examples)
endif()

set(GADS_LUA_EXAMPLE ${CMAKE_CURRENT_SOURCE_DIR}/lua/gads_send_example.lua
    CACHE INTERNAL "the Lua example client")
install(FILES lua/gads_send_example.lua java/GadsSendExample.java
        DESTINATION ${CMAKE_INSTALL_DATADIR}/gads/examples)
