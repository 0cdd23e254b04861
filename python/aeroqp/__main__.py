from aeroqp.cli import main

raise SystemExit(main())
