from brickrl.cli import main

main(prog_name="brickrl")
