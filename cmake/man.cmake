# SPDX-License-Identifier: MIT
# Man pages, written in scdoc (man/*.scd): ambler(1), ambler-puppet(5),
# ambler-motion(5). Optional like the backends: without scdoc they are not
# built (scripts/install-deps.sh installs it). The build keeps each page as
# plain roff (build/man/, read by tests/install/test-man.sh) and installs it
# gzipped, as Debian does.
find_program(AMBLER_SCDOC scdoc)
set(AMBLER_MAN_PAGES ambler.1 ambler-puppet.5 ambler-motion.5)
if(AMBLER_SCDOC)
  set(AMBLER_MAN_DIR ${CMAKE_BINARY_DIR}/man)
  set(outputs "")
  foreach(page IN LISTS AMBLER_MAN_PAGES)
    string(REGEX REPLACE ".*\\." "" section ${page})
    set(scd ${CMAKE_SOURCE_DIR}/man/${page}.scd)
    add_custom_command(OUTPUT ${AMBLER_MAN_DIR}/${page} ${AMBLER_MAN_DIR}/${page}.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${AMBLER_MAN_DIR}
      COMMAND sh -c "'${AMBLER_SCDOC}' <'${scd}' >'${AMBLER_MAN_DIR}/${page}'"
      COMMAND sh -c "gzip -9nc '${AMBLER_MAN_DIR}/${page}' >'${AMBLER_MAN_DIR}/${page}.gz'"
      DEPENDS ${scd}
      COMMENT "Generating man page ${page}"
      VERBATIM)
    list(APPEND outputs ${AMBLER_MAN_DIR}/${page} ${AMBLER_MAN_DIR}/${page}.gz)
    install(FILES ${AMBLER_MAN_DIR}/${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  endforeach()
  add_custom_target(man ALL DEPENDS ${outputs})
else()
  message(STATUS "scdoc not found: the man pages are not built (Debian: scdoc)")
endif()
