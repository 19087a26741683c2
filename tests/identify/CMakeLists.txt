mcrsim_add_test(test_identify SOURCES test_identify.cpp DEPS mcrsim_identify)
# Instrumented code runs about ten times slower: the identification scenario is shortened there.
if(MCRSIM_SANITIZE)
  target_compile_definitions(test_identify PRIVATE MCRSIM_SANITIZED=1)
endif()
