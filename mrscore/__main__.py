from mrscore.cli import main

main()
