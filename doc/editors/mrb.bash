# mrb.bash -- bash completion for mrb: its commands, its options, model
# files and, after regress, folders and reference files.  Install: source
# it from ~/.bashrc, or copy it to /usr/share/bash-completion/completions/mrb.
# tests/editors.sh checks the lists against mrb's own.
_mrb()
{
    local cur prev
    cur=${COMP_WORDS[COMP_CWORD]}
    prev=${COMP_WORDS[COMP_CWORD-1]}
    local commands="check matrices run static modal transient statespace frequency draw regress study help"
    local options="-D --define -P --param -o --output -q --quiet --no-plot --max-bodies --max-iterations
                   --max-evaluations --max-includes --max-output --modes --update --table --monte-carlo --vary
                   --seed -j --jobs -h --help --version"
    case $prev in
        -o|--output) COMPREPLY=($(compgen -d -- "$cur")); return ;;
        -P|--param) COMPREPLY=($(compgen -f -- "$cur")); return ;;
        --table) COMPREPLY=($(compgen -f -X '!*.csv' -- "$cur") $(compgen -d -- "$cur")); return ;;
        --monte-carlo|--vary|--seed|-j|--jobs) return ;;
        -D|--define|--max-*) return ;;
        help) COMPREPLY=($(compgen -W "${commands% help}" -- "$cur")); return ;;
    esac
    if [[ $cur == -* ]]; then
        COMPREPLY=($(compgen -W "$options" -- "$cur"))
        return
    fi
    local i have_cmd=
    for ((i = 1; i < COMP_CWORD; i++)); do
        case ${COMP_WORDS[i]} in
            check|matrices|run|static|modal|transient|statespace|frequency|draw|study) have_cmd=1 ;;
            regress) have_cmd=regress ;;
        esac
    done
    if [[ -z $have_cmd ]]; then
        COMPREPLY=($(compgen -W "$commands" -- "$cur"))
    elif [[ $have_cmd == regress ]]; then
        # folders of models and their reference files, or one reference file
        COMPREPLY=($(compgen -f -X '!*.ref' -- "$cur") $(compgen -d -- "$cur"))
    else
        COMPREPLY=($(compgen -f -X '!*.mrb' -- "$cur") $(compgen -d -- "$cur"))
    fi
}
complete -F _mrb -o filenames mrb
