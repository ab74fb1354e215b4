# exo-controller: the controller core of common/controller as a DDS service (the shell only).
exo_executable(exo-controller SOURCES main.cpp LIBS exo_controller exo_service exo_dds exo_idl)
