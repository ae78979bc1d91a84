from bondlift.cli import main

raise SystemExit(main())
