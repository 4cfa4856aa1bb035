# What the .deb installs besides the programs (packaging/build-deb.sh):
# the unit, the system user, the GPIO udev rule, the configuration and the scenes.
install(FILES ${PROJECT_SOURCE_DIR}/systemd/lippmann.service DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/60-lippmann-gpio.rules DESTINATION lib/udev/rules.d)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/lippmann-sysusers.conf DESTINATION lib/sysusers.d RENAME lippmann.conf)
install(FILES lippmann.toml DESTINATION /etc/lippmann)
install(DIRECTORY DESTINATION /etc/lippmann/lippmann.toml.d)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lippmann/scenes)
install(FILES ${PROJECT_SOURCE_DIR}/rigs/default.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/lippmann/rigs)
install(FILES ${PROJECT_SOURCE_DIR}/docs/daemon.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
