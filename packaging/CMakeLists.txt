# What the packages install besides the programs: the configuration and the
# scenes. The unit, the udev rule and the system user are installed by
# debhelper from debian/ (links to systemd/): dh_installsystemd,
# dh_installudev, dh_installsysusers write the maintainer scripts that go
# with them (docs/packaging.md).
install(FILES lippmann.toml DESTINATION /etc/lippmann)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lippmann/scenes)
install(FILES ${PROJECT_SOURCE_DIR}/rigs/default.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/lippmann/rigs)
