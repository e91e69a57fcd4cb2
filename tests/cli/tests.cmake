# scanfit_test(cli_tests ...) added as tests land
