# scanfit_test(core_tests ...) added as tests land
