# The bus contract: C++ headers generated from messages/*.lcm by lcm-gen at build time, never
# committed. One struct per file, named as the file, package arm_msgs.
file(GLOB ARM_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(ARM_LCM_OUT ${CMAKE_CURRENT_BINARY_DIR}/include)
set(ARM_LCM_HEADERS "")
foreach(lcm_file ${ARM_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND ARM_LCM_HEADERS ${ARM_LCM_OUT}/arm_msgs/${type_name}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${ARM_LCM_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ARM_LCM_OUT}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${ARM_LCM_OUT} ${ARM_LCM_FILES}
  # lcm-gen's string decode overflows on a length of INT32_MIN and reads past the packet (one
  # packet crashed a node; found by tests/fuzz): refuse string lengths < 1.
  COMMAND ${CMAKE_COMMAND} -DDIR=${ARM_LCM_OUT}/arm_msgs -P ${CMAKE_CURRENT_SOURCE_DIR}/harden_generated.cmake
  DEPENDS ${ARM_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/harden_generated.cmake
  COMMENT "lcm-gen: generating C++ for ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm"
  VERBATIM)
add_custom_target(arm_messages_gen DEPENDS ${ARM_LCM_HEADERS})
# Python types for the same files (lcm-gen --python), for tools/python/arm_logs and anyone
# reading logs in Python: <build>/python/arm_msgs/<type>.py. Built by default, never committed.
set(ARM_LCM_PY_OUT ${CMAKE_BINARY_DIR}/python)
set(ARM_LCM_PY_FILES ${ARM_LCM_PY_OUT}/arm_msgs/__init__.py)
foreach(lcm_file ${ARM_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND ARM_LCM_PY_FILES ${ARM_LCM_PY_OUT}/arm_msgs/${type_name}.py)
endforeach()
add_custom_command(
  OUTPUT ${ARM_LCM_PY_FILES}
  # lcm-gen adds to an existing __init__.py: start from none so a removed type leaves no import
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${ARM_LCM_PY_OUT}/arm_msgs
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ARM_LCM_PY_OUT}
  COMMAND ${LCM_GEN} --python --ppath ${ARM_LCM_PY_OUT} ${ARM_LCM_FILES}
  DEPENDS ${ARM_LCM_FILES}
  COMMENT "lcm-gen: generating Python for ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm"
  VERBATIM)
add_custom_target(arm_messages_python ALL DEPENDS ${ARM_LCM_PY_FILES})

# A jar of the same types (lcm-gen --java, javac), for LCM's spy (tools/lcm-spy):
# <build>/java/arm_msgs.jar, classes arm_msgs.<type>. Built by default where a JDK and LCM's
# Java library (Debian's liblcm-java: /usr/share/java/lcm.jar) are installed; skipped otherwise.
find_package(Java COMPONENTS Development QUIET)
find_file(ARM_LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
if(Java_FOUND AND ARM_LCM_JAR)
  set(ARM_LCM_JAVA_OUT ${CMAKE_BINARY_DIR}/java)
  set(ARM_LCM_JAVA_FILES "")
  foreach(lcm_file ${ARM_LCM_FILES})
    get_filename_component(type_name ${lcm_file} NAME_WE)
    list(APPEND ARM_LCM_JAVA_FILES ${ARM_LCM_JAVA_OUT}/src/arm_msgs/${type_name}.java)
  endforeach()
  add_custom_command(
    OUTPUT ${ARM_LCM_JAVA_OUT}/arm_msgs.jar
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${ARM_LCM_JAVA_OUT}/src ${ARM_LCM_JAVA_OUT}/classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ARM_LCM_JAVA_OUT}/src ${ARM_LCM_JAVA_OUT}/classes
    COMMAND ${LCM_GEN} --java --jpath ${ARM_LCM_JAVA_OUT}/src ${ARM_LCM_FILES}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp ${ARM_LCM_JAR}
            -d ${ARM_LCM_JAVA_OUT}/classes ${ARM_LCM_JAVA_FILES}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${ARM_LCM_JAVA_OUT}/arm_msgs.jar -C ${ARM_LCM_JAVA_OUT}/classes .
    DEPENDS ${ARM_LCM_FILES}
    COMMENT "lcm-gen --java, javac: ${ARM_LCM_JAVA_OUT}/arm_msgs.jar"
    VERBATIM)
  add_custom_target(arm_messages_java ALL DEPENDS ${ARM_LCM_JAVA_OUT}/arm_msgs.jar)
else()
  message(STATUS "arm_msgs.jar (for tools/lcm-spy) not built: needs a JDK and liblcm-java")
endif()

add_library(arm_messages INTERFACE)
add_dependencies(arm_messages arm_messages_gen)
# SYSTEM: generated code is not ours to fix warnings in.
target_include_directories(arm_messages SYSTEM INTERFACE $<BUILD_INTERFACE:${ARM_LCM_OUT}>
                                                  $<INSTALL_INTERFACE:include>)
target_link_libraries(arm_messages INTERFACE PkgConfig::LCM)
target_include_directories(arm_messages INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)

# Plumbing every node and tool shares (session ids, clock, signals, the command-line
# conventions); no LCM inside.
add_library(arm_node_support src/node_support.cpp src/network_namespace.cpp src/command_line.cpp)
target_include_directories(arm_node_support PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:include>)
target_link_libraries(arm_node_support PRIVATE fmt::fmt CLI11::CLI11)
set_source_files_properties(src/command_line.cpp PROPERTIES
                            COMPILE_DEFINITIONS ARM_PROJECT_VERSION="${PROJECT_VERSION}"
                            COMPILE_OPTIONS "${ARM_COLD_CODE_OPTIONS}")

# Message authentication (HMAC-SHA256 with a shared key, OpenSSL's libcrypto); no LCM inside.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(arm_message_auth src/message_auth.cpp)
target_include_directories(arm_message_auth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(arm_message_auth PUBLIC OpenSSL::Crypto)

# The newest seq per sender (bounded, least recently used forgotten): the replay rules of the
# plant's command gate and the controller's selections; and LiveSequence, the controller's rules
# for its plant's state seqs (a forged jump far ahead cannot lock it out). Pure, no LCM; a
# library of its own so that the pure gate links only this, and the controller nothing of the
# plant.
add_library(arm_sender_seq_memory src/sender_seq_memory.cpp src/live_sequence.cpp)
target_include_directories(arm_sender_seq_memory PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
