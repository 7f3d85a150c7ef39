fn main() {
    std::process::exit(isph::cli::main());
}
