exo_test(test_idl_roundtrip SOURCES idl_roundtrip_test.cpp LIBS exo_idl exo_can LABELS unit)
